// `vitreo render` / `vitreo simulate` end to end, as a user runs them: one-line errors with a
// non-zero exit code and nothing written for bad input; the same bytes across runs, thread
// counts and cache-versus-direct rendering; the video beside the frames.
#include <gtest/gtest.h>

#include "RunVitreo.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

using vitreo::test::lineCount;
using vitreo::test::RunResult;

RunResult runCommandLine(const std::string& args, const std::string& env = "") {
    return vitreo::test::runVitreoLine(args, env);
}

std::string readFile(const fs::path& p) {
    return vitreo::readFileText(p);
}

fs::path tempDir(const std::string& name) {
    return vitreo::test::testOutputDir(name);
}

const std::string kTiny = std::string(VITREO_SOURCE_DIR) + "/tests/tools/data/tiny.json";

}  // namespace

TEST(RenderCommand, MalformedCommandLinesGiveOneLineAndExitCode2) {
    for (const char* args : {"render --frames x", "render --size 0x4", "bogus", "render a b",
                             "render --gl vulkan " /* bad backend */}) {
        SCOPED_TRACE(args);
        const RunResult r =
            runCommandLine(std::string(args) + " -o " + tempDir("bad-cli").string());
        EXPECT_NE(r.exitCode, 0);
        EXPECT_EQ(lineCount(r.all()), 1) << r.all();
        EXPECT_NE(r.all().find("error"), std::string::npos) << r.all();
    }
    EXPECT_EQ(runCommandLine("render --frames x").exitCode, 2);
}

TEST(RenderCommand, HelpDocumentsEveryOption) {
    const RunResult r = runCommandLine("render --help");
    EXPECT_EQ(r.exitCode, 0);
    for (const char* option : {"--output", "--frames", "--size", "--gl", "--cache", "--quiet"})
        EXPECT_NE(r.all().find(option), std::string::npos) << option;
    EXPECT_EQ(runCommandLine("--version").exitCode, 0);
}

TEST(RenderCommand, BadInputWritesNothing) {
    const fs::path out = tempDir("bad-input");
    const RunResult missing = runCommandLine("render /no/such/scene.json -o " + out.string());
    EXPECT_EQ(missing.exitCode, 1);
    EXPECT_NE(missing.all().find("/no/such/scene.json"), std::string::npos) << missing.all();
    EXPECT_EQ(lineCount(missing.all()), 1) << missing.all();
    EXPECT_FALSE(fs::exists(out));

    const fs::path bad = fs::path(VITREO_BINARY_DIR) / "test-output" / "bad-scene.json";
    fs::create_directories(bad.parent_path());
    std::ofstream(bad)
        << R"({ "format": "vitreo-scene", "version": 1, "render": { "width": -1 } })";
    const RunResult range = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(range.exitCode, 1);
    EXPECT_NE(range.all().find("/render/width"), std::string::npos) << range.all();
    EXPECT_FALSE(fs::exists(out));

    const RunResult frames = runCommandLine("render " + kTiny + " --frames 2:9 -o " + out.string());
    EXPECT_EQ(frames.exitCode, 2) << frames.all();
    EXPECT_FALSE(fs::exists(out));

    // A lattice that would not fit in memory is refused before allocating, naming the key.
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
                              "vitreous": { "spacing_mm": 0.02 } })";
    const RunResult huge = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(huge.exitCode, 1);
    EXPECT_NE(huge.all().find("/vitreous/spacing_mm"), std::string::npos) << huge.all();
    EXPECT_NE(huge.all().find("GiB"), std::string::npos) << huge.all();
    EXPECT_FALSE(fs::exists(out));

    // A corrupt mesh file: the error names it.
    const fs::path mesh = bad.parent_path() / "corrupt.obj";
    std::ofstream(mesh) << "v 1 2\nf 1 2 7 9\nthis is not an OBJ file\n";
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "spacing_mm": 1.0 },
        "instruments": [ { "type": "vitrector", "mesh": "corrupt.obj",
                           "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] } ] })";
    const RunResult corrupt = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(corrupt.exitCode, 1);
    EXPECT_NE(corrupt.all().find("corrupt.obj"), std::string::npos) << corrupt.all();
    EXPECT_EQ(lineCount(corrupt.all()), 1) << corrupt.all();
    EXPECT_FALSE(fs::exists(out));

    // A missing and a corrupt .vdb gel, and an unreadable gray image for the 2D gel.
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "vdb", "file": "nope.vdb" } })";
    const RunResult noVdb = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(noVdb.exitCode, 1);
    EXPECT_NE(noVdb.all().find("/vitreous/file: file not found"), std::string::npos) << noVdb.all();
    const fs::path vdb = bad.parent_path() / "corrupt.vdb";
    std::ofstream(vdb) << "not an OpenVDB file";
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "vdb", "file": "corrupt.vdb" } })";
    const RunResult badVdb = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(badVdb.exitCode, 1);
    EXPECT_NE(badVdb.all().find("corrupt.vdb"), std::string::npos) << badVdb.all();
    EXPECT_EQ(lineCount(badVdb.all()), 1) << badVdb.all();
    std::ofstream(bad) << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "image", "file": "corrupt.vdb" } })";
    const RunResult badImage = runCommandLine("render " + bad.string() + " -o " + out.string());
    EXPECT_EQ(badImage.exitCode, 1);
    EXPECT_NE(badImage.all().find("cannot read image"), std::string::npos) << badImage.all();
    EXPECT_FALSE(fs::exists(out));

    const RunResult unwritable = runCommandLine("render " + kTiny + " -o /proc/vitreo-out --quiet");
    EXPECT_EQ(unwritable.exitCode, 1);
    EXPECT_NE(unwritable.all().find("/proc/vitreo-out"), std::string::npos) << unwritable.all();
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
    const RunResult sim = runCommandLine("simulate " + kTiny + " --quiet -o " + cache.string());
    ASSERT_EQ(sim.exitCode, 0) << sim.all();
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
    const RunResult stopped =
        runCommandLine("render " + kTiny + " --size 320x240 --quiet -o " + out.string(),
                       "timeout --preserve-status -s INT 1.5");
    EXPECT_TRUE(stopped.exitCode == 130 || stopped.exitCode == 0) << stopped.all();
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
    const RunResult rerun =
        runCommandLine("render " + kTiny + " --size 320x240 --quiet -o " + out.string());
    EXPECT_EQ(rerun.exitCode, 0) << rerun.all();
    for (const char* f : {"frame_0000.png", "frame_0001.png", "frame_0002.png", "summary.json"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
}

// The output pattern is user text: a printf directive in it must neither crash the program
// nor reach printf, and a bad one is refused when the scene is read, before any folder exists.
TEST(RenderCommand, BadOutputPatternIsRefusedBeforeAnythingIsWritten) {
    const fs::path dir = tempDir("bad-pattern");
    fs::create_directories(dir);
    const fs::path out = dir / "frames";
    for (const char* pattern : {"%n%04d.png", "%s%s%s%s%04d.png", "frame_%04d.tiff"}) {
        SCOPED_TRACE(pattern);
        const fs::path scene = dir / "scene.json";
        std::ofstream(scene) << R"({ "format": "vitreo-scene", "version": 1,
            "vitreous": { "spacing_mm": 1.0 }, "output": { "pattern": ")"
                             << pattern << R"(" } })";
        const RunResult r = runCommandLine("render " + scene.string() + " -o " + out.string());
        EXPECT_EQ(r.exitCode, 1) << r.all();
        EXPECT_EQ(lineCount(r.all()), 1) << r.all();
        EXPECT_NE(r.all().find("scene.json: /output/pattern: "), std::string::npos) << r.all();
        EXPECT_FALSE(fs::exists(out));
    }
}

// The scene's own output pattern names the frames everywhere, the farm's completeness check
// included.
TEST(RenderCommand, OwnOutputPatternNamesTheFramesAndTheFarmFindsThem) {
    const fs::path dir = tempDir("own-pattern");
    fs::create_directories(dir);
    const fs::path scene = dir / "scene.json";
    std::string text = readFile(kTiny);
    text.replace(text.find("../../../scenes/meshes/vitrector.obj"),
                 std::string("../../../scenes/meshes/vitrector.obj").size(),
                 std::string(VITREO_SOURCE_DIR) + "/scenes/meshes/vitrector.obj");
    text.insert(text.rfind('}'), R"(, "output": { "pattern": "shot_%04d.png" })");
    std::ofstream(scene) << text;
    // The farm's layout, made here without Slurm: the cache, the frames, one part's summary.
    ASSERT_EQ(
        runCommandLine("simulate " + scene.string() + " --quiet -o " + (dir / "cache").string())
            .exitCode,
        0);
    fs::create_directories(dir / "parts");
    const RunResult r = runCommandLine("render --cache " + (dir / "cache").string() +
                                       " --quiet -o " + (dir / "frames").string() + " --summary " +
                                       (dir / "parts" / "summary_0000.json").string());
    ASSERT_EQ(r.exitCode, 0) << r.all();
    for (const char* f : {"shot_0000.png", "shot_0001.png", "shot_0002.png"})
        EXPECT_TRUE(fs::exists(dir / "frames" / f)) << f;
    EXPECT_FALSE(fs::exists(dir / "frames" / "frame_0000.png"));
    const RunResult check = runCommandLine("farm --internal-check " + dir.string());
    EXPECT_EQ(check.exitCode, 0) << check.all();
    EXPECT_NE(readFile(dir / "summary.json").find("\"complete\": true"), std::string::npos);
}

// An .exr pattern gives linear float RGBA in OpenEXR files (magic number 76 2f 31 01).
TEST(RenderCommand, ExrPatternWritesOpenExrFrames) {
    const fs::path dir = tempDir("exr-pattern");
    fs::create_directories(dir);
    std::string text = readFile(kTiny);
    text.replace(text.find("../../../scenes/meshes/vitrector.obj"),
                 std::string("../../../scenes/meshes/vitrector.obj").size(),
                 std::string(VITREO_SOURCE_DIR) + "/scenes/meshes/vitrector.obj");
    text.insert(text.rfind('}'), R"(, "output": { "pattern": "f%03d.exr" })");
    std::ofstream(dir / "scene.json") << text;
    const RunResult r = runCommandLine("render " + (dir / "scene.json").string() +
                                       " --frames 0:0 --quiet -o " + (dir / "out").string());
    ASSERT_EQ(r.exitCode, 0) << r.all();
    const std::string exr = readFile(dir / "out" / "f000.exr");
    ASSERT_GE(exr.size(), 4u);
    EXPECT_EQ(exr.substr(0, 4), std::string("\x76\x2f\x31\x01", 4));
}

// A truncated fundus image: vitreo's one line (libpng's own messages never reach the user),
// the JSON path, and no output folder.
TEST(RenderCommand, TruncatedFundusImageIsOneLineAndWritesNothing) {
    const fs::path dir = tempDir("truncated-fundus");
    fs::create_directories(dir);
    std::vector<unsigned char> png;
    ASSERT_TRUE(cv::imencode(".png", cv::Mat(48, 64, CV_8UC3, cv::Scalar(20, 60, 200)), png));
    std::ofstream(dir / "fundus.png", std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size() / 2));
    std::string text = readFile(kTiny);
    text.replace(text.find("../../../scenes/meshes/vitrector.obj"),
                 std::string("../../../scenes/meshes/vitrector.obj").size(),
                 std::string(VITREO_SOURCE_DIR) + "/scenes/meshes/vitrector.obj");
    text.insert(text.find("\"vitreous\""), R"("eye": { "fundus_image": "fundus.png" }, )");
    std::ofstream(dir / "scene.json") << text;
    const RunResult r =
        runCommandLine("render " + (dir / "scene.json").string() + " -o " + (dir / "out").string());
    EXPECT_EQ(r.exitCode, 1) << r.all();
    EXPECT_EQ(lineCount(r.all()), 1) << r.all();
    EXPECT_NE(r.all().find("/eye/fundus_image"), std::string::npos) << r.all();
    EXPECT_NE(r.all().find("truncated PNG"), std::string::npos) << r.all();
    EXPECT_EQ(r.all().find("libpng"), std::string::npos) << r.all();
    EXPECT_FALSE(fs::exists(dir / "out"));
}

// The video encoded as the sequence renders, decoded again here: one frame per PNG, each close
// to its PNG. H.264 at constant rate factor 18 keeps the mean absolute error under 2 of 255 on
// these images; 4 leaves room for the codec's blocks at 64x48 (a macroblock is 16 px).
TEST(RenderCommand, VideoHoldsEveryFrameCloseToItsPng) {
    const fs::path out = tempDir("video");
    const fs::path video = out / "sequence.mp4";
    const RunResult r = runCommandLine("render " + kTiny + " --size 160x120 --quiet -o " +
                                       out.string() + " --video " + video.string());
    ASSERT_EQ(r.exitCode, 0) << r.all();
    cv::VideoCapture capture(video.string(), cv::CAP_FFMPEG);
    ASSERT_TRUE(capture.isOpened());
    EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 24.0, 1e-3);
    int n = 0;
    cv::Mat frame;
    while (capture.read(frame)) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", n);
        const cv::Mat png = cv::imread((out / name).string(), cv::IMREAD_COLOR);
        ASSERT_FALSE(png.empty()) << name;
        ASSERT_EQ(frame.size(), png.size());
        cv::Mat diff;
        cv::absdiff(frame, png, diff);
        const cv::Scalar mean = cv::mean(diff);
        EXPECT_LT((mean[0] + mean[1] + mean[2]) / 3, 4.0) << name;
        ++n;
    }
    EXPECT_EQ(n, 3);
    const nlohmann::json summary = nlohmann::json::parse(readFile(out / "summary.json"));
    EXPECT_EQ(summary["video"], video.string());
    EXPECT_EQ(summary["totals"]["frames"], 3);
    for (const auto& e : fs::directory_iterator(out))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);

    // --no-png: the video and the summary, no image files.
    const fs::path only = tempDir("video-only");
    const RunResult v = runCommandLine("render " + kTiny + " --quiet --no-png -o " + only.string() +
                                       " --video " + (only / "s.webm").string());
    ASSERT_EQ(v.exitCode, 0) << v.all();
    EXPECT_TRUE(fs::exists(only / "s.webm"));
    EXPECT_FALSE(fs::exists(only / "frame_0000.png"));
    cv::VideoCapture webm((only / "s.webm").string(), cv::CAP_FFMPEG);
    int m = 0;
    while (webm.read(frame)) ++m;
    EXPECT_EQ(m, 3);
}

TEST(RenderCommand, VideoOptionsAreCheckedBeforeAnythingIsWritten) {
    const fs::path out = tempDir("video-bad");
    fs::remove_all(out);
    const RunResult ext = runCommandLine("render " + kTiny + " --quiet -o " + out.string() +
                                         " --video " + (out / "s.avi").string());
    EXPECT_EQ(ext.exitCode, 1);
    EXPECT_EQ(lineCount(ext.err), 1u) << ext.err;
    EXPECT_NE(ext.err.find("s.avi"), std::string::npos) << ext.err;
    EXPECT_NE(ext.err.find(".mp4"), std::string::npos) << ext.err;
    const RunResult alone =
        runCommandLine("render " + kTiny + " --quiet --no-png -o " + out.string());
    EXPECT_EQ(alone.exitCode, 2);
    EXPECT_NE(alone.err.find("--video"), std::string::npos) << alone.err;
    EXPECT_FALSE(fs::exists(out));
}

namespace vitreo {
namespace stereo_render {

// --stereo writes the microscope's two views; --stereo-layout one image made of them, checked
// here pixel by pixel against the pair; bad combinations are refused before anything is
// written.
TEST(RenderCommand, StereoWritesTheViewsAndTheirLayouts) {
    const fs::path pair = tempDir("stereo-pair");
    const RunResult r = runCommandLine(
        "render " + kTiny + " --frames 0:0 --size 96x72 --quiet --stereo -o " + pair.string());
    ASSERT_EQ(r.exitCode, 0) << r.all();
    const cv::Mat left = cv::imread((pair / "frame_0000_left.png").string(), cv::IMREAD_UNCHANGED);
    const cv::Mat right =
        cv::imread((pair / "frame_0000_right.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(left.empty());
    ASSERT_FALSE(right.empty());
    EXPECT_FALSE(fs::exists(pair / "frame_0000.png"));
    EXPECT_GT(cv::norm(left, right, cv::NORM_L1), 0.0);  // two different views
    const nlohmann::json summary = nlohmann::json::parse(readFile(pair / "summary.json"));
    EXPECT_EQ(summary["frames"][0]["files"]["left"], "frame_0000_left.png");
    EXPECT_NEAR(summary["stereo"]["base_mm"].get<double>(), 22.0, 1e-12);
    EXPECT_NEAR(summary["stereo"]["working_distance_mm"].get<double>(), 200.0, 1e-12);

    const fs::path sbs = tempDir("stereo-sbs");
    ASSERT_EQ(runCommandLine("render " + kTiny + " --frames 0:0 --size 96x72 --quiet --stereo " +
                             "--stereo-layout side-by-side -o " + sbs.string())
                  .exitCode,
              0);
    const cv::Mat wide = cv::imread((sbs / "frame_0000.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(wide.size(), cv::Size(192, 72));
    EXPECT_EQ(cv::norm(wide(cv::Rect(0, 0, 96, 72)), left, cv::NORM_INF), 0.0);
    EXPECT_EQ(cv::norm(wide(cv::Rect(96, 0, 96, 72)), right, cv::NORM_INF), 0.0);

    const fs::path ana = tempDir("stereo-anaglyph");
    ASSERT_EQ(runCommandLine("render " + kTiny + " --frames 0:0 --size 96x72 --quiet --stereo " +
                             "--stereo-layout anaglyph -o " + ana.string())
                  .exitCode,
              0);
    const cv::Mat red = cv::imread((ana / "frame_0000.png").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(red.size(), left.size());
    std::vector<cv::Mat> a, l, rr;
    cv::split(red, a), cv::split(left, l), cv::split(right, rr);  // B, G, R, A
    EXPECT_EQ(cv::norm(a[2], l[2], cv::NORM_INF), 0.0);           // red from the left view
    EXPECT_EQ(cv::norm(a[1], rr[1], cv::NORM_INF), 0.0);          // green and blue from the right
    EXPECT_EQ(cv::norm(a[0], rr[0], cv::NORM_INF), 0.0);

    const fs::path bad = tempDir("stereo-bad");
    fs::remove_all(bad);
    for (const std::string& args :
         std::vector<std::string>{" --stereo-layout anaglyph", " --stereo --stereo-layout mirrored",
                                  " --stereo --video " + (bad / "s.mp4").string()}) {
        const RunResult b =
            runCommandLine("render " + kTiny + " --quiet -o " + bad.string() + args);
        EXPECT_EQ(b.exitCode, 2) << args << ": " << b.all();
        EXPECT_EQ(lineCount(b.err), 1u) << b.err;
        EXPECT_FALSE(fs::exists(bad)) << args;
    }
}

}  // namespace stereo_render
}  // namespace vitreo
