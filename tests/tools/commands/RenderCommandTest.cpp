// `vitreo render` / `vitreo simulate` end to end, as a user runs them: one-line errors with a
// non-zero exit code and nothing written for bad input; the same bytes across runs, thread
// counts and cache-versus-direct rendering.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct ProcessResult {
    int exitCode;
    std::string output;  // stdout and stderr
};

ProcessResult runCommandLine(const std::string& args, const std::string& env = "") {
    const std::string command = env + " " + VITREO_EXE + " " + args + " 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string out;
    std::array<char, 4096> buffer;
    while (std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe))
        out.append(buffer.data(), n);
    const int status = pclose(pipe);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string readFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

fs::path tempDir(const std::string& name) {
    const fs::path dir = fs::path(VITREO_BINARY_DIR) / "test-output" / name;
    fs::remove_all(dir);
    return dir;
}

const std::string kTiny = std::string(VITREO_SOURCE_DIR) + "/tests/tools/data/tiny.json";

int lineCount(const std::string& s) {
    return int(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace

TEST(RenderCommand, MalformedCommandLinesGiveOneLineAndExitCode2) {
    for (const char* args : {"render --frames x", "render --size 0x4", "bogus", "render a b",
                             "render --gl vulkan " /* bad backend */}) {
        SCOPED_TRACE(args);
        const ProcessResult r =
            runCommandLine(std::string(args) + " -o " + tempDir("bad-cli").string());
        EXPECT_NE(r.exitCode, 0);
        EXPECT_EQ(lineCount(r.output), 1) << r.output;
        EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
    }
    EXPECT_EQ(runCommandLine("render --frames x").exitCode, 2);
}

TEST(RenderCommand, HelpDocumentsEveryOption) {
    const ProcessResult r = runCommandLine("render --help");
    EXPECT_EQ(r.exitCode, 0);
    for (const char* option : {"--output", "--frames", "--size", "--gl", "--cache", "--quiet"})
        EXPECT_NE(r.output.find(option), std::string::npos) << option;
    EXPECT_EQ(runCommandLine("--version").exitCode, 0);
}

TEST(RenderCommand, BadInputWritesNothing) {
    const fs::path out = tempDir("bad-input");
    const ProcessResult missing = runCommandLine("render /no/such/scene.json -o " + out.string());
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.output.find("/no/such/scene.json"), std::string::npos) << missing.output;
    EXPECT_EQ(lineCount(missing.output), 1) << missing.output;
    EXPECT_FALSE(fs::exists(out));

    const fs::path bad = fs::path(VITREO_BINARY_DIR) / "test-output" / "bad-scene.json";
    fs::create_directories(bad.parent_path());
    std::ofstream(bad)
        << R"({ "format": "vitreo-scene", "version": 1, "render": { "width": -1 } })";
    const ProcessResult range = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(range.exitCode, 1);
    EXPECT_NE(range.output.find("/render/width"), std::string::npos) << range.output;
    EXPECT_FALSE(fs::exists(out));

    const ProcessResult frames =
        runCommandLine("render " + kTiny + " --frames 2:9 -o " + out.string());
    EXPECT_EQ(frames.exitCode, 2) << frames.output;
    EXPECT_FALSE(fs::exists(out));

    // A lattice that would not fit in memory is refused before allocating, naming the key.
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
                              "vitreous": { "spacing_mm": 0.02 } })";
    const ProcessResult huge = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(huge.exitCode, 1);
    EXPECT_NE(huge.output.find("/vitreous/spacing_mm"), std::string::npos) << huge.output;
    EXPECT_NE(huge.output.find("GiB"), std::string::npos) << huge.output;
    EXPECT_FALSE(fs::exists(out));

    // A corrupt mesh file: the error names it.
    const fs::path mesh = bad.parent_path() / "corrupt.obj";
    std::ofstream(mesh) << "v 1 2\nf 1 2 7 9\nthis is not an OBJ file\n";
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "spacing_mm": 1.0 },
        "instruments": [ { "type": "vitrector", "mesh": "corrupt.obj",
                           "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] } ] })";
    const ProcessResult corrupt = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(corrupt.exitCode, 1);
    EXPECT_NE(corrupt.output.find("corrupt.obj"), std::string::npos) << corrupt.output;
    EXPECT_EQ(lineCount(corrupt.output), 1) << corrupt.output;
    EXPECT_FALSE(fs::exists(out));

    // A missing and a corrupt .vdb gel, and an unreadable gray image for the 2D gel.
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "vdb", "file": "nope.vdb" } })";
    const ProcessResult noVdb = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(noVdb.exitCode, 1);
    EXPECT_NE(noVdb.output.find("/vitreous/file: file not found"), std::string::npos)
        << noVdb.output;
    const fs::path vdb = bad.parent_path() / "corrupt.vdb";
    std::ofstream(vdb) << "not an OpenVDB file";
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "vdb", "file": "corrupt.vdb" } })";
    const ProcessResult badVdb = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(badVdb.exitCode, 1);
    EXPECT_NE(badVdb.output.find("corrupt.vdb"), std::string::npos) << badVdb.output;
    EXPECT_EQ(lineCount(badVdb.output), 1) << badVdb.output;
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "image", "file": "corrupt.vdb" } })";
    const ProcessResult badImage = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(badImage.exitCode, 1);
    EXPECT_NE(badImage.output.find("cannot read image"), std::string::npos) << badImage.output;
    EXPECT_FALSE(fs::exists(out));

    const ProcessResult unwritable =
        runCommandLine("render " + kTiny + " -o /proc/vitreo-out --quiet");
    EXPECT_EQ(unwritable.exitCode, 1);
    EXPECT_NE(unwritable.output.find("/proc/vitreo-out"), std::string::npos) << unwritable.output;
}

TEST(RenderCommand, SameBytesAcrossRunsThreadsAndCache) {
    const fs::path a = tempDir("det-a"), b = tempDir("det-b"), cache = tempDir("det-cache"),
                   c = tempDir("det-c");
    ASSERT_EQ(runCommandLine("render " + kTiny + " --quiet -o " + a.string(),
                             "VITREO_THREADS=2 LP_NUM_THREADS=2")
                  .exitCode,
              0);
    ASSERT_EQ(runCommandLine("render " + kTiny + " --quiet -o " + b.string(),
                             "VITREO_THREADS=1 LP_NUM_THREADS=1")
                  .exitCode,
              0);
    const ProcessResult sim = runCommandLine("simulate " + kTiny + " --quiet -o " + cache.string());
    ASSERT_EQ(sim.exitCode, 0) << sim.output;
    // Two processes, each a part of the sequence, as on a farm.
    ASSERT_EQ(runCommandLine("render --cache " + cache.string() + " --frames 0:1 --quiet -o " +
                             c.string())
                  .exitCode,
              0);
    ASSERT_EQ(runCommandLine("render --cache " + cache.string() + " --frames 2:2 --quiet -o " +
                             c.string())
                  .exitCode,
              0);
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png"}) {
        SCOPED_TRACE(f);
        const std::string ref = readFile(a / f);
        ASSERT_FALSE(ref.empty());
        EXPECT_EQ(ref, readFile(b / f)) << "thread count changed the bytes";
        EXPECT_EQ(ref, readFile(c / f)) << "cache render differs from the direct render";
        EXPECT_TRUE(fs::exists(cache / (std::string(f).substr(0, 10) + ".vdb")));
    }
    EXPECT_TRUE(fs::exists(a / "summary.json"));
    const std::string summary = readFile(a / "summary.json");
    for (const char* key : {"\"sim_ms\"", "\"render_ms\"", "\"elements\"", "\"peak_rss_mb\""})
        EXPECT_NE(summary.find(key), std::string::npos) << key;
    // Only complete files: no temporaries left behind.
    for (const auto& e : fs::directory_iterator(a))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

TEST(RenderCommand, InterruptLeavesOnlyCompleteFilesAndRerunFinishes) {
    const fs::path out = tempDir("interrupt");
    // Ctrl-C (SIGINT) shortly after the start: the run stops after the frame in progress.
    const ProcessResult stopped =
        runCommandLine("render " + kTiny + " --size 320x240 --quiet -o " + out.string(),
                       "timeout --preserve-status -s INT 1.5");
    EXPECT_TRUE(stopped.exitCode == 130 || stopped.exitCode == 0) << stopped.output;
    if (fs::exists(out))
        for (const auto& e : fs::directory_iterator(out)) {
            const std::string name = e.path().filename().string();
            EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
            if (e.path().extension() == ".png") {
                const std::string bytes = readFile(e.path());
                // A complete PNG ends with its IEND chunk.
                ASSERT_GE(bytes.size(), 12u);
                EXPECT_EQ(bytes.substr(bytes.size() - 8, 4), "IEND") << name;
            }
        }
    const ProcessResult rerun =
        runCommandLine("render " + kTiny + " --size 320x240 --quiet -o " + out.string());
    EXPECT_EQ(rerun.exitCode, 0) << rerun.output;
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png", "summary.json"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
}
