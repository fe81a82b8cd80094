// Hostile input to the real program, as a user would give it: every kind of bad scene (and file
// a scene names) gets one line on stderr that names the file and the place, an exit code in
// 1..123, no output folder, within seconds and bounded memory, from render, simulate and farm.
// Then mutated example scenes, which must either render or be refused by the same contract.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include "RunVitreo.h"

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using vitreo::test::lineCount;
using vitreo::test::RunResult;

const fs::path kSource(VITREO_SOURCE_DIR);
const bool kSanitizerBuild = std::getenv("VITREO_SANITIZER_BUILD") != nullptr;

void writeBytes(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
}

std::string readText(const fs::path& file) {
    return vitreo::readFileText(file);
}

// CRC-32 of PNG chunks (ISO 3309, as the PNG specification gives it), to write corrupt PNGs
// whose chunks are intact: the damage reaches the decoder, not the chunk check.
std::uint32_t crc32(const std::string& bytes) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : bytes) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

std::string bigEndian(std::uint32_t v) {
    return {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
}

std::string pngChunk(const std::string& type, const std::string& data) {
    return bigEndian(std::uint32_t(data.size())) + type + data + bigEndian(crc32(type + data));
}

// A gray PNG of the given size whose IDAT holds `idat` (not a zlib stream: the decoder fails).
std::string pngWithIdat(std::uint32_t width, std::uint32_t height, const std::string& idat) {
    const std::string ihdr = bigEndian(width) + bigEndian(height) + std::string("\x08\0\0\0\0", 5);
    return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", idat) +
           pngChunk("IEND", "");
}

// The tiny test scene with `edit` applied to its text, written as DIR/scene.json, with its
// mesh path made absolute so that the scene can live anywhere.
fs::path tinySceneWith(const fs::path& dir, const std::string& from, const std::string& to) {
    std::string text = readText(kSource / "tests/tools/data/tiny.json");
    text = std::regex_replace(text, std::regex("\\.\\./\\.\\./\\.\\./scenes/"),
                              (kSource / "scenes").string() + "/");
    if (!from.empty()) {
        const std::size_t at = text.find(from);
        EXPECT_NE(at, std::string::npos) << from;
        if (at != std::string::npos) text.replace(at, from.size(), to);
    }
    writeBytes(dir / "scene.json", text);
    return dir / "scene.json";
}

struct Contract {
    std::string command;
    RunResult result;
    double seconds = 0;
};

// Runs COMMAND SCENE with its output in OUT, timed.
Contract run(const std::string& command, const fs::path& scene, const fs::path& out) {
    std::vector<std::string> args{command, scene.string(), "-o", out.string()};
    if (command == "render") args.insert(args.end(), {"--frames", "0:0", "--quiet"});
    if (command == "simulate") args.insert(args.end(), {"--frames", "0:0", "--quiet"});
    if (command == "farm") args.insert(args.end(), {"--slurm", "--dry-run"});
    const auto t0 = std::chrono::steady_clock::now();
    Contract c{command, vitreo::test::runVitreo(args, "timeout 120"), 0};
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return c;
}

// The contract for refused input: one line naming what it must, 1..123, nothing written, fast.
void expectRefused(const Contract& c, const fs::path& out, const std::string& says) {
    const std::string& err = c.result.err;
    SCOPED_TRACE(c.command + ": " + err);
    EXPECT_GE(c.result.exitCode, 1);
    EXPECT_LE(c.result.exitCode, 123);
    EXPECT_EQ(lineCount(err), 1);
    EXPECT_EQ(err.rfind("vitreo: error: ", 0), 0u);
    EXPECT_NE(err.find(says), std::string::npos) << "expected: " << says;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_LT(c.seconds, kSanitizerBuild ? 60.0 : 10.0);
}

// Peak resident memory of the children run so far (getrusage keeps the largest).
double childPeakRssMb() {
    rusage usage{};
    getrusage(RUSAGE_CHILDREN, &usage);
    return double(usage.ru_maxrss) / 1024.0;
}

struct HostileCase {
    std::string name, from, to, says;
    std::vector<std::pair<std::string, std::string>> files;  // written next to the scene
};

TEST(HostileInput, EveryKindIsOneLineWithItsPlaceAndNothingWritten) {
    const fs::path root = vitreo::test::testOutputDir("hostile-input");
    const std::string deep = std::string(100000, '[') + std::string(100000, ']');
    const std::string head = R"("title": "tiny test scene",)";
    const std::string mesh = (kSource / "scenes/meshes/vitrector.obj").string();
    const std::vector<HostileCase> cases{
        {"deep-nesting", head, "\"title\": " + deep + ",", "nested deeper than 64 levels", {}},
        {"number-overflow", "\"spacing_mm\": 0.8", "\"spacing_mm\": 1e400", "scene.json:7:", {}},
        {"duplicate-key", head, head + R"( "title": "again",)", "appears twice", {}},
        {"not-utf8", "tiny test scene", "tiny \xff scene", "a byte that is not UTF-8", {}},
        {"format-pattern",
         "\"timeline\"",
         R"("output": { "pattern": "%s%n%d.png" }, "timeline")",
         "/output/pattern",
         {}},
        {"bad-extension",
         "\"timeline\"",
         R"("output": { "pattern": "f_%04d.bmp" }, "timeline")",
         "/output/pattern",
         {}},
        {"up-parallel",
         "\"fov_deg\": 13",
         R"("fov_deg": 13, "up": [0, -4, 53])",
         "/camera/keyframes/0/up",
         {}},
        {"huge-fundus",
         head,
         head + R"( "eye": { "fundus_image": "big.png" },)",
         "/eye/fundus_image",
         {{"big.png", pngWithIdat(20000, 20000, "x")}}},
        {"corrupt-fundus",
         head,
         head + R"( "eye": { "fundus_image": "bad.png" },)",
         "not a decodable PNG (IDAT: incorrect header check)",
         {{"bad.png", pngWithIdat(8, 8, "garbage!")}}},
        {"empty-fundus",
         head,
         head + R"( "eye": { "fundus_image": "empty.png" },)",
         "an empty file (expected an image)",
         {{"empty.png", ""}}},
        {"text-as-mesh",
         mesh,
         "words.obj",
         "/instruments/0/mesh",
         {{"words.obj", "this is not a mesh\njust words\n"}}},
        {"ply-count",
         mesh,
         "huge.ply",
         "declares '2000000000' entries",
         {{"huge.ply",
           "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\n"
           "end_header\n0\n"}}},
        {"truncated-vdb",
         R"("vitreous": { "spacing_mm": 0.8,)",
         R"("vitreous": { "source": "vdb", "file": "cut.vdb",)",
         "/vitreous/file: ",
         {{"cut.vdb", std::string("\x20\x42\x44\x56\0\0\0\0\xdf\0\0\0", 12)}}},
        {"not-vdb",
         R"("vitreous": { "spacing_mm": 0.8,)",
         R"("vitreous": { "source": "vdb", "file": "words.vdb",)",
         "not an OpenVDB file",
         {{"words.vdb", "hello\n"}}},
        {"too-many-lamps",
         R"("instruments": [)",
         R"("instruments": [ { "type": "light_pipe", "keyframes": [ { "tip_mm": [0, 0, 0], )"
         R"("direction": [0, 0, -1] } ] }, { "type": "light_pipe", "keyframes": [ { "tip_mm": )"
         R"([0, 0, 0], "direction": [0, 0, -1] } ] },)",
         "/instruments/3/type: a light pipe beyond the 2 lamps",
         {}},
    };
    for (const HostileCase& hc : cases) {
        SCOPED_TRACE(hc.name);
        const fs::path dir = root / hc.name;
        fs::create_directories(dir);
        for (const auto& [name, bytes] : hc.files) writeBytes(dir / name, bytes);
        const fs::path scene = tinySceneWith(dir, hc.from, hc.to);
        for (const std::string command : {"render", "simulate", "farm"}) {
            const fs::path out = dir / ("out-" + command);
            const Contract c = run(command, scene, out);
            expectRefused(c, out, hc.says);
            EXPECT_NE(c.result.err.find(dir.string()), std::string::npos) << c.result.err;
        }
    }
    // Paths that are not regular files, given as the scene.
    mkfifo((root / "fifo.json").c_str(), 0600);
    fs::create_directories(root / "folder.json");
    for (const fs::path scene : {fs::path("/dev/zero"), root / "fifo.json", root / "folder.json"})
        for (const std::string command : {"render", "simulate"})
            expectRefused(run(command, scene, root / "out"), root / "out", scene.string());
    if (!kSanitizerBuild) EXPECT_LT(childPeakRssMb(), 1024.0);
}

TEST(HostileInput, MaxMemoryRefusesWhatWouldNotFit) {
    const fs::path root = vitreo::test::testOutputDir("max-memory");
    fs::create_directories(root);
    const fs::path scene = tinySceneWith(root, "\"spacing_mm\": 0.8", "\"spacing_mm\": 0.1");
    for (const std::string command : {"render", "simulate"}) {
        const RunResult r = vitreo::test::runVitreo(
            {command, scene.string(), "-o", (root / "out").string(), "--max-memory", "64M"});
        SCOPED_TRACE(r.err);
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_EQ(lineCount(r.err), 1);
        EXPECT_NE(r.err.find("/vitreous/spacing_mm: a lattice of"), std::string::npos);
        EXPECT_NE(r.err.find("budget of 64 MiB (set by --max-memory)"), std::string::npos);
        EXPECT_FALSE(fs::exists(root / "out"));
        const RunResult bad = vitreo::test::runVitreo(
            {command, scene.string(), "-o", (root / "out").string(), "--max-memory", "lots"});
        EXPECT_EQ(bad.exitCode, 2) << bad.err;
        EXPECT_NE(bad.err.find("--max-memory 'lots'"), std::string::npos) << bad.err;
    }
}

TEST(HostileInput, AShortCacheIsRefusedBeforeAnyFrameIsWritten) {
    const fs::path root = vitreo::test::testOutputDir("short-cache");
    const std::string tiny = (kSource / "tests/tools/data/tiny.json").string();
    ASSERT_EQ(vitreo::test::runVitreo(
                  {"simulate", tiny, "-o", (root / "cache").string(), "--frames", "0:1", "--quiet"})
                  .exitCode,
              0);
    Contract c{"render --cache",
               vitreo::test::runVitreo({"render", "--cache", (root / "cache").string(), "-o",
                                        (root / "out").string(), "--quiet"}),
               0};
    expectRefused(c, root / "out", "frame_0002.vdb: cached frame missing");
}

// ---- Mutated example scenes: the contract for whatever the mutation made.

// One deterministic mutation of `text` (a seeded engine: the same mutants every run).
std::string mutate(std::string text, std::mt19937& rng) {
    static const std::array<const char*, 12> numbers{"1e400",
                                                     "-1",
                                                     "0",
                                                     "1e9",
                                                     "-1e-300",
                                                     "2147483648",
                                                     "0.0001",
                                                     "-0",
                                                     "1e-400",
                                                     "3.5",
                                                     "99999999999999999999",
                                                     "[]"};
    static const std::array<const char*, 9> strings{
        "\"\"",  "\"/dev/zero\"",      "\"..\"",         "\"%s%n%d.png\"",          "\"\\u0000\"",
        "\"/\"", "\"frame_%04d.exr\"", "\"light_pipe\"", "\"meshes/vitrector.obj\""};
    std::uniform_int_distribution<int> kind(0, 5);
    const auto at = [&](std::size_t n) {
        return std::uniform_int_distribution<std::size_t>(0, n ? n - 1 : 0)(rng);
    };
    switch (kind(rng)) {
        case 0: {  // a number replaced
            std::vector<std::pair<std::size_t, std::size_t>> spans;
            const std::regex number(R"(-?\d+(\.\d+)?([eE][-+]?\d+)?)");
            for (auto it = std::sregex_iterator(text.begin(), text.end(), number);
                 it != std::sregex_iterator(); ++it)
                spans.emplace_back(std::size_t(it->position()), std::size_t(it->length()));
            if (spans.empty()) return text;
            const auto [pos, len] = spans[at(spans.size())];
            return text.replace(pos, len, numbers[at(numbers.size())]);
        }
        case 1: {  // a string value replaced
            std::vector<std::pair<std::size_t, std::size_t>> spans;
            const std::regex value(R"(: *("[^"\n]*"))");
            for (auto it = std::sregex_iterator(text.begin(), text.end(), value);
                 it != std::sregex_iterator(); ++it)
                spans.emplace_back(std::size_t(it->position(1)), std::size_t(it->length(1)));
            if (spans.empty()) return text;
            const auto [pos, len] = spans[at(spans.size())];
            return text.replace(pos, len, strings[at(strings.size())]);
        }
        case 2: {  // bytes cut out
            const std::size_t pos = at(text.size()), len = 1 + at(40);
            return text.erase(pos, len);
        }
        case 3: {  // a structural character put in
            static const std::string chars = "{}[],:\"\\/*";
            return text.insert(at(text.size()), 1, chars[at(chars.size())]);
        }
        case 4: {  // a line repeated (duplicate keys, extra elements)
            std::vector<std::size_t> starts{0};
            for (std::size_t i = 0; i < text.size(); ++i)
                if (text[i] == '\n') starts.push_back(i + 1);
            const std::size_t line = at(starts.size());
            const std::size_t end = text.find('\n', starts[line]);
            const std::string copy = text.substr(starts[line], end - starts[line] + 1);
            return text.insert(starts[line], copy);
        }
        default: {  // the file cut short
            return text.substr(0, at(text.size()));
        }
    }
}

TEST(HostileInput, MutatedExampleScenesRenderOrAreRefusedByTheContract) {
    const fs::path root = vitreo::test::testOutputDir("mutated-scenes");
    fs::create_directories(root);
    std::mt19937 rng(20261218);
    const int perScene = kSanitizerBuild ? 4 : 12;
    int refused = 0, rendered = 0;
    for (const char* name :
         {"default.json", "side_cutaway.json", "membrane.json", "shadow_study.json"}) {
        std::string original = readText(kSource / "scenes" / name);
        // Absolute mesh paths, so that the mutants can live in the test's folder.
        original = std::regex_replace(original, std::regex("\"meshes/"),
                                      "\"" + (kSource / "scenes/meshes").string() + "/");
        for (int i = 0; i < perScene; ++i) {
            std::string text = original;
            for (int m = 0, n = 1 + int(rng() % 3); m < n; ++m) text = mutate(text, rng);
            const fs::path scene =
                root / (fs::path(name).stem().string() + "-" + std::to_string(i) + ".json");
            writeBytes(scene, text);
            const fs::path out = root / "out";
            fs::remove_all(out);
            // Small and short, so that a mutant that is still a good scene renders quickly.
            const auto t0 = std::chrono::steady_clock::now();
            const RunResult r =
                vitreo::test::runVitreo({"render", scene.string(), "-o", out.string(), "--frames",
                                         "0:0", "--size", "32x24", "--quiet"},
                                        "timeout 120");
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            SCOPED_TRACE(scene.string() + ": exit " + std::to_string(r.exitCode) + ": " + r.err);
            if (r.exitCode == 0) {
                ++rendered;
                EXPECT_TRUE(fs::exists(out / "summary.json"));
                continue;
            }
            ++refused;
            EXPECT_GE(r.exitCode, 1);
            EXPECT_LE(r.exitCode, 123);
            EXPECT_EQ(lineCount(r.err), 1);
            EXPECT_EQ(r.err.rfind("vitreo: error: ", 0), 0u);
            EXPECT_EQ(r.err.find("internal error"), std::string::npos);
            EXPECT_NE(r.err.find(root.string()), std::string::npos);  // names the file
            EXPECT_FALSE(fs::exists(out));
            EXPECT_LT(seconds, kSanitizerBuild ? 60.0 : 10.0);
        }
    }
    EXPECT_GT(refused, 0);
    std::printf("mutants: %d refused, %d rendered\n", refused, rendered);
}

}  // namespace
