// vitreo diff: metrics with known answers, idiff's threshold semantics and exit codes, folders,
// diff images, the JSON report, and the HTML report loaded in headless Chromium.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <string>

#include "tools/DiffReport.h"
#include "tools/Error.h"
#include "tools/ImageDiff.h"

namespace fs = std::filesystem;
using namespace vitreo::diff;

namespace {

// A fresh folder for one test's files under the build folder.
fs::path freshDir(const std::string& name) {
    const fs::path dir = fs::path(VITREO_BINARY_DIR) / "test-output" / "diff" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// Writes a PNG whose channel c (R, G, B, A order; gray for 1) at (x, y) is value(x, y, c).
void writePng(const fs::path& file, int w, int h, int channels, int bits,
              const std::function<int(int, int, int)>& value) {
    cv::Mat m(h, w, CV_MAKETYPE(bits == 16 ? CV_16U : CV_8U, channels));
    static const int kCvChannel3[] = {2, 1, 0}, kCvChannel4[] = {2, 1, 0, 3};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) {
                const int cv = channels == 3 ? kCvChannel3[c] : channels == 4 ? kCvChannel4[c] : c;
                const int v = value(x, y, c);
                if (bits == 16)
                    m.ptr<std::uint16_t>(y)[x * channels + cv] = static_cast<std::uint16_t>(v);
                else
                    m.ptr<std::uint8_t>(y)[x * channels + cv] = static_cast<std::uint8_t>(v);
            }
    fs::create_directories(file.parent_path());
    ASSERT_TRUE(cv::imwrite(file.string(), m)) << file;
}

// Deterministic noise in [-amplitude, amplitude] (a hash of the position, no RNG state).
int noise(int x, int y, int c, int amplitude) {
    if (amplitude == 0) return 0;
    std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^
                      static_cast<std::uint32_t>(y) * 19349663u ^
                      static_cast<std::uint32_t>(c) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return static_cast<int>(h % static_cast<std::uint32_t>(2 * amplitude + 1)) - amplitude;
}

std::string frameName(int i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    return name;
}

std::string shellQuote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

std::string slurp(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

struct RunResult {
    int exitCode = -1;
    std::string out, err;
};

// Runs a shell command line, capturing stdout and stderr.
RunResult runShell(const std::string& command) {
    static int counter = 0;
    const fs::path dir = fs::path(VITREO_BINARY_DIR) / "test-output" / "diff" / "run";
    fs::create_directories(dir);
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const fs::path out = dir / ("out-" + tag), err = dir / ("err-" + tag);
    const int status = std::system((command + " >" + shellQuote(out.string()) + " 2>" +
                                    shellQuote(err.string()) + " </dev/null")
                                       .c_str());
    RunResult r;
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    fs::remove(out);
    fs::remove(err);
    return r;
}

RunResult runVitreo(const std::vector<std::string>& args) {
    std::string command = shellQuote(VITREO_EXE);
    for (const std::string& a : args) command += " " + shellQuote(a);
    return runShell(command);
}

bool haveProgram(const std::string& name) {
    return std::system(("command -v " + name + " >/dev/null 2>&1").c_str()) == 0;
}

// A smooth colour gradient with some structure, the base of most pairs here.
int gradient(int x, int y, int c) {
    return (x * 7 + y * 3 + c * 40 + (x / 8 + y / 8) % 2 * 30) % 256;
}

// See SsimAndFlipAgreeWithReferenceImplementations.
constexpr double kOracleSsim = 0.7600397584228306;
constexpr double kOracleFlip = 0.20335841178894043;

}  // namespace

TEST(Diff, IdenticalImagesPassWithZeroErrors) {
    const fs::path dir = freshDir("identical");
    writePng(dir / "a.png", 40, 30, 3, 8, gradient);
    writePng(dir / "b.png", 40, 30, 3, 8, gradient);
    const FrameResult r = compareFiles(dir / "a.png", dir / "b.png", Thresholds{});
    ASSERT_TRUE(r.metrics) << r.message;
    EXPECT_EQ(r.verdict, Verdict::Pass);
    EXPECT_EQ(r.metrics->maxError, 0);
    EXPECT_EQ(r.metrics->meanError, 0);
    EXPECT_EQ(r.metrics->rmsError, 0);
    EXPECT_TRUE(std::isinf(r.metrics->psnr));
    EXPECT_EQ(r.metrics->ssim, 1.0);
    EXPECT_EQ(r.metrics->flip, 0.0);
    EXPECT_EQ(r.metrics->failPixels, 0);
    const RunResult run = runVitreo({"diff", (dir / "a.png").string(), (dir / "b.png").string()});
    EXPECT_EQ(run.exitCode, 0) << run.out;
    EXPECT_NE(run.out.find("PASS"), std::string::npos) << run.out;
}

TEST(Diff, KnownPixelChangeGivesExactErrors) {
    const fs::path dir = freshDir("known");
    const int w = 20, h = 10;
    writePng(dir / "a.png", w, h, 3, 8, [](int, int, int) { return 0; });
    // One channel of one pixel goes from 0 to 255: an error of exactly 1.
    writePng(dir / "b.png", w, h, 3, 8,
             [](int x, int y, int c) { return x == 3 && y == 4 && c == 1 ? 255 : 0; });
    const FrameResult r = compareFiles(dir / "a.png", dir / "b.png", Thresholds{});
    ASSERT_TRUE(r.metrics);
    const Metrics& m = *r.metrics;
    const double n = w * h * 3;  // idiff averages over all channel values
    EXPECT_EQ(m.maxError, 1.0);
    EXPECT_EQ(m.maxX, 3);
    EXPECT_EQ(m.maxY, 4);
    EXPECT_EQ(m.maxChannel, 1);
    EXPECT_DOUBLE_EQ(m.meanError, 1.0 / n);
    EXPECT_DOUBLE_EQ(m.rmsError, std::sqrt(1.0 / n));
    EXPECT_DOUBLE_EQ(m.psnr, 20 * std::log10(1 / std::sqrt(1.0 / n)));
    EXPECT_EQ(m.failPixels, 1);
    EXPECT_EQ(m.warnPixels, 1);
    EXPECT_DOUBLE_EQ(m.failPercent(), 100.0 / (w * h));
    EXPECT_EQ(r.verdict, Verdict::Fail);

    // Two channels of one pixel changed by 51/255 = 0.2 each, on a mid-gray image.
    writePng(dir / "c.png", w, h, 3, 8, [](int, int, int) { return 100; });
    writePng(dir / "d.png", w, h, 3, 8,
             [](int x, int y, int c) { return x == 0 && y == 9 && c != 1 ? 151 : 100; });
    const Metrics m2 = *compareFiles(dir / "c.png", dir / "d.png", Thresholds{}).metrics;
    EXPECT_NEAR(m2.maxError, 0.2, 1e-7);
    EXPECT_NEAR(m2.meanError, 2 * 0.2 / n, 1e-9);
    EXPECT_NEAR(m2.rmsError, std::sqrt(2 * 0.04 / n), 1e-8);
    EXPECT_EQ(m2.failPixels, 1);  // a pixel counts once, however many channels fail
    EXPECT_EQ(m2.maxChannel, 0);  // the first in scan order
}

TEST(Diff, SixteenBitGrayAndAlphaAreNormalised) {
    const fs::path dir = freshDir("bits");
    writePng(dir / "a.png", 16, 16, 1, 16, [](int x, int, int) { return x * 4000; });
    writePng(dir / "b.png", 16, 16, 1, 16,
             [](int x, int y, int) { return x * 4000 + (x == 5 && y == 5 ? 1 : 0); });
    const FrameResult r = compareFiles(dir / "a.png", dir / "b.png", Thresholds{});
    ASSERT_TRUE(r.metrics);
    EXPECT_EQ(r.bitDepth, 16);
    EXPECT_EQ(r.channels, 1);
    EXPECT_NEAR(r.metrics->maxError, 1.0 / 65535, 1e-9);
    // One 16-bit step passes a threshold of half an 8-bit step.
    Thresholds t;
    t.fail = t.warn = 0.5 / 255;
    EXPECT_EQ(compareFiles(dir / "a.png", dir / "b.png", t).verdict, Verdict::Pass);

    // RGBA: alpha differences count in the numeric metrics, not in SSIM and FLIP.
    writePng(dir / "c.png", 16, 16, 4, 8, [](int x, int, int c) { return c == 3 ? 255 : x * 10; });
    writePng(dir / "d.png", 16, 16, 4, 8, [](int x, int, int c) { return c == 3 ? 0 : x * 10; });
    const FrameResult ra = compareFiles(dir / "c.png", dir / "d.png", Thresholds{});
    ASSERT_TRUE(ra.metrics);
    EXPECT_EQ(ra.metrics->maxError, 1.0);
    EXPECT_EQ(ra.metrics->maxChannel, 3);
    EXPECT_DOUBLE_EQ(ra.metrics->meanError, 0.25);
    EXPECT_EQ(ra.metrics->ssim, 1.0);
    EXPECT_EQ(ra.metrics->flip, 0.0);
}

TEST(Diff, SsimIsOneForIdenticalAndFallsWithNoise) {
    const fs::path dir = freshDir("ssim");
    writePng(dir / "ref.png", 64, 48, 3, 8, gradient);
    double lastSsim = 1.0 + 1e-12, lastFlip = -1;
    for (int amplitude : {0, 4, 16, 48}) {
        const fs::path noisy = dir / ("noise" + std::to_string(amplitude) + ".png");
        writePng(noisy, 64, 48, 3, 8, [&](int x, int y, int c) {
            return std::clamp(gradient(x, y, c) + noise(x, y, c, amplitude), 0, 255);
        });
        const Metrics m = *compareFiles(dir / "ref.png", noisy, Thresholds{}).metrics;
        if (amplitude == 0) {
            EXPECT_EQ(m.ssim, 1.0);
            EXPECT_EQ(m.flip, 0.0);
        } else {
            EXPECT_LT(m.ssim, lastSsim) << amplitude;
            EXPECT_GT(m.flip, lastFlip) << amplitude;
        }
        EXPECT_GE(m.flip, 0.0);
        EXPECT_LE(m.flip, 1.0);
        lastSsim = m.ssim;
        lastFlip = m.flip;
    }
    EXPECT_LT(lastSsim, 0.9);
}

// Reference values from independent implementations on the same synthetic pair: SSIM from
// scikit-image 0.26 (structural_similarity, gaussian_weights=True, sigma=1.5,
// use_sample_covariance=False, data_range=1, averaged over R, G, B) and mean LDR-FLIP from
// NVIDIA's flip-evaluator 1.7 (flip_evaluator.evaluate(ref, test, "LDR")). The tolerances
// allow for float arithmetic and FLIP's border handling.
TEST(Diff, SsimAndFlipAgreeWithReferenceImplementations) {
    const fs::path dir = freshDir("oracle");
    writePng(dir / "ref.png", 96, 64, 3, 8, gradient);
    writePng(dir / "test.png", 96, 64, 3, 8, [](int x, int y, int c) {
        const int shifted = gradient(x + (y > 30 ? 1 : 0), y, c);
        return std::clamp(shifted + noise(x, y, c, 12), 0, 255);
    });
    const Metrics m = *compareFiles(dir / "ref.png", dir / "test.png", Thresholds{}).metrics;
    EXPECT_NEAR(m.ssim, kOracleSsim, 2e-5);
    EXPECT_NEAR(m.flip, kOracleFlip, 2e-4 * kOracleFlip + 1e-6);
}

TEST(Diff, ThresholdVerdictsFollowIdiff) {
    const fs::path dir = freshDir("thresholds");
    // 10 of 100 pixels differ by 25/255 (~0.098) in one channel.
    writePng(dir / "a.png", 10, 10, 3, 8, [](int, int, int) { return 100; });
    writePng(dir / "b.png", 10, 10, 3, 8,
             [](int, int y, int c) { return y == 2 && c == 0 ? 125 : 100; });
    const fs::path a = dir / "a.png", b = dir / "b.png";
    auto verdict = [&](Thresholds t) { return compareFiles(a, b, t).verdict; };
    Thresholds t;
    t.fail = 0.05;
    t.failPercent = 10;  // 10 failing pixels are not more than 10%
    t.warn = 0.05;
    t.warnPercent = 10;
    EXPECT_EQ(verdict(t), Verdict::Pass);
    t.failPercent = 9.9;
    EXPECT_EQ(verdict(t), Verdict::Fail);
    t.failPercent = 10;
    t.warnPercent = 9.9;
    EXPECT_EQ(verdict(t), Verdict::Warn);
    t.warnPercent = 10;
    t.hardWarn = 0.09;
    EXPECT_EQ(verdict(t), Verdict::Warn);
    t.hardFail = 0.09;
    EXPECT_EQ(verdict(t), Verdict::Fail);
    t = Thresholds{};
    t.fail = 0.1;  // above the error: no pixel fails
    t.warn = 0.05;
    EXPECT_EQ(verdict(t), Verdict::Warn);

    // The same through the program: exit codes 0, 1, 2.
    auto run = [&](std::vector<std::string> extra) {
        std::vector<std::string> args = {"diff", a.string(), b.string()};
        args.insert(args.end(), extra.begin(), extra.end());
        return runVitreo(args).exitCode;
    };
    EXPECT_EQ(
        run({"--fail", "0.05", "--fail-percent", "10", "--warn", "0.05", "--warn-percent", "10"}),
        0);
    EXPECT_EQ(run({"--fail", "0.1", "--warn", "0.05"}), 1);
    EXPECT_EQ(run({"--fail", "0.05", "--fail-percent", "9.9"}), 2);
    EXPECT_EQ(run({"-fail", "0.05", "-failpercent", "50", "-hardfail", "0.09"}), 2);
    EXPECT_EQ(run({}), 2);
}

TEST(Diff, SizeOrChannelMismatchExits3) {
    const fs::path dir = freshDir("mismatch");
    writePng(dir / "a.png", 10, 10, 3, 8, gradient);
    writePng(dir / "small.png", 10, 9, 3, 8, gradient);
    writePng(dir / "rgba.png", 10, 10, 4, 8, gradient);
    const RunResult size =
        runVitreo({"diff", (dir / "a.png").string(), (dir / "small.png").string()});
    EXPECT_EQ(size.exitCode, 3) << size.out;
    EXPECT_NE(size.out.find("10x10"), std::string::npos) << size.out;
    EXPECT_NE(size.out.find("10x9"), std::string::npos) << size.out;
    const RunResult channels =
        runVitreo({"diff", (dir / "a.png").string(), (dir / "rgba.png").string()});
    EXPECT_EQ(channels.exitCode, 3) << channels.out;
    EXPECT_NE(channels.out.find("channel"), std::string::npos) << channels.out;
}

TEST(Diff, UnreadableFileExits4NamingIt) {
    const fs::path dir = freshDir("unreadable");
    writePng(dir / "a.png", 10, 10, 3, 8, gradient);
    {
        std::ofstream junk(dir / "junk.png", std::ios::binary);
        junk << "this is not a PNG";
    }
    for (const fs::path& bad : {dir / "absent.png", dir / "junk.png"}) {
        const RunResult r = runVitreo({"diff", (dir / "a.png").string(), bad.string()});
        EXPECT_EQ(r.exitCode, 4) << r.out << r.err;
        // One line on stderr, naming the file.
        EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
    EXPECT_THROW(readImage(dir / "junk.png"), vitreo::IoError);
}

TEST(Diff, FoldersMatchFramesByNameAndNameMissingOnes) {
    const fs::path dir = freshDir("folders");
    for (int i = 0; i < 3; ++i) writePng(dir / "ref" / frameName(i), 12, 8, 3, 8, gradient);
    for (int i : {0, 1, 5}) writePng(dir / "new" / frameName(i), 12, 8, 3, 8, gradient);
    const RunResult r = runVitreo({"diff", (dir / "ref").string(), (dir / "new").string(), "--json",
                                   "--diff-out", (dir / "diff").string()});
    EXPECT_EQ(r.exitCode, 2) << r.out << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["verdict"], "fail");
    EXPECT_EQ(j["exitCode"], 2);
    EXPECT_EQ(j["summary"]["frames"], 4);
    EXPECT_EQ(j["summary"]["pass"], 2);
    EXPECT_EQ(j["summary"]["missing"], 2);
    std::map<std::string, nlohmann::json> byName;
    for (const auto& f : j["frames"]) byName[f["name"]] = f;
    EXPECT_EQ(byName[frameName(2)]["missing"], "test");
    EXPECT_NE(byName[frameName(2)]["message"].get<std::string>().find(frameName(2)),
              std::string::npos);
    EXPECT_EQ(byName[frameName(5)]["missing"], "reference");
    EXPECT_EQ(byName[frameName(0)]["metrics"]["psnr"], nullptr);  // infinite
    EXPECT_EQ(byName[frameName(0)]["metrics"]["ssim"], 1.0);
    // Diff images for the compared frames only, no temporary files left.
    std::vector<std::string> written;
    for (const auto& e : fs::directory_iterator(dir / "diff"))
        written.push_back(e.path().filename().string());
    std::sort(written.begin(), written.end());
    EXPECT_EQ(written, (std::vector<std::string>{frameName(0), frameName(1)}));

    // The text report names the missing frame too.
    const RunResult text = runVitreo({"diff", (dir / "ref").string(), (dir / "new").string()});
    EXPECT_EQ(text.exitCode, 2);
    EXPECT_NE(text.out.find(frameName(2) + " is missing in the test folder"), std::string::npos)
        << text.out;
}

TEST(Diff, FolderResultsDoNotDependOnThreads) {
    const fs::path dir = freshDir("threads");
    for (int i = 0; i < 6; ++i) {
        writePng(dir / "ref" / frameName(i), 64, 40, 3, 8, gradient);
        writePng(dir / "new" / frameName(i), 64, 40, 3, 8, [i](int x, int y, int c) {
            return std::clamp(gradient(x, y, c) + noise(x + i, y, c, 3 * i), 0, 255);
        });
    }
    auto run = [&](int threads) {
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        return toJson(compareFolders(dir / "ref", dir / "new", Thresholds{})).dump();
    };
    EXPECT_EQ(run(1), run(4));
}

TEST(Diff, DiffImagesAreWritten) {
    const fs::path dir = freshDir("diffout");
    writePng(dir / "a.png", 8, 4, 3, 8, [](int, int, int) { return 100; });
    writePng(dir / "b.png", 8, 4, 3, 8,
             [](int x, int y, int c) { return x == 2 && y == 1 && c == 2 ? 151 : 100; });
    const RunResult r =
        runVitreo({"diff", (dir / "a.png").string(), (dir / "b.png").string(), "--diff-out",
                   (dir / "abs.png").string(), "--diff-style", "abs", "--diff-scale", "2"});
    EXPECT_EQ(r.exitCode, 2) << r.out << r.err;
    const Image d = readImage(dir / "abs.png");
    ASSERT_EQ(d.channels, 3);
    EXPECT_NEAR(d.at(2, 1, 2), 0.4, 0.5 / 255);  // |0.2| x 2
    EXPECT_EQ(d.at(0, 0, 0), 0.0f);
    EXPECT_EQ(d.at(2, 1, 0), 0.0f);

    // The FLIP heat map: black where the images agree, brighter at the change.
    EXPECT_EQ(runVitreo({"diff", (dir / "a.png").string(), (dir / "b.png").string(), "-o",
                         (dir / "flip.png").string()})
                  .exitCode,
              2);
    const Image f = readImage(dir / "flip.png");
    EXPECT_EQ(f.width, 8);
    EXPECT_GT(f.at(2, 1, 0) + f.at(2, 1, 1) + f.at(2, 1, 2), 0.1f);
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().rfind(".", 0), std::string::npos)
            << "temporary file left: " << e.path();
}

TEST(Diff, JsonReportHasEveryMetric) {
    const fs::path dir = freshDir("json");
    writePng(dir / "a.png", 16, 16, 3, 8, gradient);
    writePng(dir / "b.png", 16, 16, 3, 8, [](int x, int y, int c) {
        return std::clamp(gradient(x, y, c) + noise(x, y, c, 8), 0, 255);
    });
    const RunResult r = runVitreo(
        {"diff", (dir / "a.png").string(), (dir / "b.png").string(), "--json", "--fail", "0.5"});
    EXPECT_EQ(r.exitCode, 1) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j["frames"].size(), 1u);
    const auto& m = j["frames"][0]["metrics"];
    for (const char* key : {"maxError", "meanError", "rmsError", "psnr", "ssim", "flip",
                            "failPixels", "failPercent", "warnPixels", "warnPercent", "pixels"})
        EXPECT_TRUE(m.contains(key)) << key;
    EXPECT_GT(m["psnr"].get<double>(), 20);
    EXPECT_EQ(j["frames"][0]["verdict"], "warn");  // default warn threshold 1e-6
    EXPECT_EQ(j["exitCode"], 1);
    EXPECT_EQ(j["thresholds"]["fail"], 0.5);
    EXPECT_EQ(j["thresholds"]["hardFail"], nullptr);
}

TEST(Diff, SequenceOf640x480FramesIsFast) {
    // 8 frames here (the 48-frame figure is in the report of issue 6). The budget is the
    // issue's "well under a second per frame" at its loosest, in CPU seconds of all threads,
    // so that a loaded machine (or a sanitised build) measures the work, not the waiting.
    const fs::path dir = freshDir("speed");
    const int frames = 8;
    for (int i = 0; i < frames; ++i) {
        writePng(dir / "ref" / frameName(i), 640, 480, 3, 8, gradient);
        writePng(dir / "new" / frameName(i), 640, 480, 3, 8, [i](int x, int y, int c) {
            return std::clamp(gradient(x, y, c) + noise(x, y + i, c, 6), 0, 255);
        });
    }
    const auto start = std::chrono::steady_clock::now();
    const std::clock_t cpuStart = std::clock();
    const DiffResult r = compareFolders(dir / "ref", dir / "new", Thresholds{});
    const double cpu = static_cast<double>(std::clock() - cpuStart) / CLOCKS_PER_SEC;
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(r.frames.size(), static_cast<std::size_t>(frames));
    std::printf("compared %d 640x480 frame pairs: %.3f s wall, %.3f CPU s (%.3f CPU s per frame)\n",
                frames, wall, cpu, cpu / frames);
    EXPECT_LT(cpu / frames, 1.0);
}

namespace {

// What idiff -v prints, parsed.
struct IdiffReport {
    int exitCode = -1;
    double mean = -1, rms = -1, psnr = -1, maxError = -1;
    long warnPixels = -1, failPixels = -1;
};

IdiffReport runIdiff(const fs::path& a, const fs::path& b, const Thresholds& t) {
    std::ostringstream cmd;
    cmd << "idiff -v -fail " << t.fail << " -failpercent " << t.failPercent << " -warn " << t.warn
        << " -warnpercent " << t.warnPercent << " " << shellQuote(a.string()) << " "
        << shellQuote(b.string());
    const RunResult r = runShell(cmd.str());
    IdiffReport rep;
    rep.exitCode = r.exitCode;
    std::istringstream lines(r.out);
    std::string line;
    int overLines = 0;
    auto after = [&](const std::string& key) -> std::optional<double> {
        const std::size_t at = line.find(key);
        if (at == std::string::npos) return std::nullopt;
        const std::string v = line.substr(at + key.size());
        if (v.rfind("inf", 0) == 0) return std::numeric_limits<double>::infinity();
        return std::stod(v);
    };
    while (std::getline(lines, line)) {
        if (auto v = after("Mean error = ")) rep.mean = *v;
        if (auto v = after("RMS error = ")) rep.rms = *v;
        if (auto v = after("Peak SNR = ")) rep.psnr = *v;
        if (auto v = after("Max error  = ")) rep.maxError = *v;
        if (line.find(" pixels (") != std::string::npos && line.find("over") != std::string::npos)
            // idiff prints the warning count first, then the failure count.
            (overLines++ == 0 ? rep.warnPixels : rep.failPixels) = std::stol(line);
    }
    return rep;
}

void expectClose(double ours, double idiffs, const char* what) {
    // idiff prints 6 significant digits.
    if (std::isinf(idiffs)) {
        EXPECT_TRUE(std::isinf(ours)) << what;
        return;
    }
    EXPECT_NEAR(ours, idiffs, 1e-5 * std::abs(idiffs) + 1e-9) << what;
}

}  // namespace

// OpenImageIO's idiff on the same pairs: every metric both report, pixel counts and exit codes.
// Known, deliberate differences (not exercised here): idiff compares images of different sizes
// or channel counts over their union (missing values read as 0) and fails; vitreo diff exits 3.
// idiff premultiplies PNG colour by alpha when reading; vitreo diff compares the stored values.
// idiff 2.4 passes any image with no failing pixel before looking at warnings (its
// -allowfailures test, default 0, comes first), so it warns only when some pixels fail;
// vitreo diff applies the documented rule, warnings independent of failures (checked below).
TEST(DiffIdiff, AgreesWithIdiffOnMetricsCountsAndExitCodes) {
    if (!haveProgram("idiff"))
        GTEST_SKIP() << "idiff is not installed (Debian package openimageio-tools); the "
                        "agreement with OpenImageIO is not checked";
    const fs::path dir = freshDir("idiff");
    struct Pair {
        std::string name;
        int channels, bits, amplitude;
        Thresholds t;
    };
    auto th = [](double fail, double failPercent, double warn, double warnPercent) {
        Thresholds t;
        t.fail = fail, t.failPercent = failPercent, t.warn = warn, t.warnPercent = warnPercent;
        return t;
    };
    const std::vector<Pair> pairs = {
        {"rgb8", 3, 8, 10, th(0.03, 5, 0.01, 100)},          // fails: 5% allowed
        {"rgb8-warn", 3, 8, 6, th(0.02, 60, 0.01, 1)},       // warns: some pixels fail
        {"rgb8-pass", 3, 8, 6, th(0.03, 100, 0.03, 100)},    // passes
        {"gray16", 1, 16, 3000, th(0.03, 10, 0.01, 50)},     //
        {"rgba8-opaque", 4, 8, 20, th(0.05, 20, 0.02, 40)},  // alpha 1 on both sides
        {"identical", 3, 8, 0, Thresholds{}},                //
    };
    for (const Pair& p : pairs) {
        SCOPED_TRACE(p.name);
        const int maxValue = p.bits == 16 ? 65535 : 255;
        auto base = [&](int x, int y, int c) {
            if (p.channels == 4 && c == 3) return maxValue;
            return gradient(x, y, c) * maxValue / 255;
        };
        const fs::path a = dir / (p.name + "-a.png"), b = dir / (p.name + "-b.png");
        writePng(a, 48, 32, p.channels, p.bits, base);
        writePng(b, 48, 32, p.channels, p.bits, [&](int x, int y, int c) {
            if (p.channels == 4 && c == 3) return maxValue;
            return std::clamp(base(x, y, c) + noise(x, y, c, p.amplitude), 0, maxValue);
        });
        const IdiffReport ref = runIdiff(a, b, p.t);
        const FrameResult ours = compareFiles(a, b, p.t);
        ASSERT_TRUE(ours.metrics) << ours.message;
        const Metrics& m = *ours.metrics;
        EXPECT_EQ(static_cast<int>(ours.verdict), ref.exitCode);
        EXPECT_EQ(
            runVitreo({"diff", a.string(), b.string(), "--fail", std::to_string(p.t.fail),
                       "--fail-percent", std::to_string(p.t.failPercent), "--warn",
                       std::to_string(p.t.warn), "--warn-percent", std::to_string(p.t.warnPercent)})
                .exitCode,
            ref.exitCode);
        if (p.amplitude == 0) {
            EXPECT_EQ(ref.exitCode, 0);
        }
        expectClose(m.meanError, ref.mean, "mean error");
        expectClose(m.rmsError, ref.rms, "RMS error");
        expectClose(m.psnr, ref.psnr, "PSNR");
        expectClose(m.maxError, ref.maxError, "max error");
        EXPECT_EQ(m.warnPixels, ref.warnPixels);
        EXPECT_EQ(m.failPixels, ref.failPixels);
    }

    // The one verdict that differs: many warnings, no failure.
    const fs::path a = dir / "rgb8-warn-a.png", b = dir / "rgb8-warn-b.png";
    const Thresholds t = th(0.5, 0, 0.01, 1);
    const IdiffReport ref = runIdiff(a, b, t);
    const FrameResult ours = compareFiles(a, b, t);
    EXPECT_EQ(ref.failPixels, 0);
    EXPECT_GT(ref.warnPixels, 0);
    EXPECT_EQ(ours.metrics->warnPixels, ref.warnPixels);
    EXPECT_EQ(ref.exitCode, 0) << "idiff now warns without failures: drop the note above";
    EXPECT_EQ(ours.verdict, Verdict::Warn);
}

namespace {

struct PageState {
    std::string dom;
    std::string attribute(const std::string& name) const {
        const std::size_t status = dom.find("id=\"vitreo-status\"");
        if (status == std::string::npos) return "<no status element>";
        const std::size_t end = dom.find('>', status);
        const std::string tag = dom.substr(status, end - status);
        const std::size_t at = tag.find(name + "=\"");
        if (at == std::string::npos) return "<no " + name + ">";
        const std::size_t begin = at + name.size() + 2;
        return tag.substr(begin, tag.find('"', begin) - begin);
    }
};

// Loads a page in headless Chromium and returns the DOM after its scripts ran.
PageState loadInChromium(const fs::path& page, const std::string& query) {
    const fs::path profile = fs::path(VITREO_BINARY_DIR) / "test-output" / "diff" / "chromium";
    const RunResult r = runShell(
        "timeout 120 chromium --headless --no-sandbox --disable-gpu --disable-dev-shm-usage "
        "--no-first-run --user-data-dir=" +
        shellQuote(profile.string()) + " --virtual-time-budget=10000 --dump-dom " +
        shellQuote("file://" + fs::absolute(page).string() + query));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return {r.out};
}

}  // namespace

TEST(DiffHtml, ReportLoadsInChromiumShowsAllImagesAndFlips) {
    const fs::path dir = freshDir("html");
    writePng(dir / "ref" / frameName(0), 40, 30, 3, 8, gradient);
    writePng(dir / "new" / frameName(0), 40, 30, 3, 8, gradient);
    writePng(dir / "ref" / frameName(1), 40, 30, 3, 8, gradient);
    writePng(dir / "new" / frameName(1), 40, 30, 3, 8, [](int x, int y, int c) {
        return std::clamp(gradient(x, y, c) + noise(x, y, c, 30), 0, 255);
    });
    writePng(dir / "ref" / frameName(2), 40, 30, 3, 8, gradient);  // missing in new
    const fs::path report = dir / "report.html";
    const RunResult r = runVitreo({"diff", (dir / "ref").string(), (dir / "new").string(), "--html",
                                   report.string(), "--quiet"});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    const std::string page = slurp(report);
    ASSERT_FALSE(page.empty());
    // Self-contained, failures first.
    EXPECT_NE(page.find("data:image/png;base64,"), std::string::npos);
    EXPECT_LT(page.find("data-verdict=\"fail\""), page.find("data-verdict=\"pass\""));
    EXPECT_NE(page.find(frameName(2) + " is missing"), std::string::npos);

    if (!haveProgram("chromium"))
        GTEST_SKIP() << "chromium is not installed (Debian package chromium); the report was "
                        "written to "
                     << report << " but not checked in a browser";
    // 2 compared frames x (reference, new, diff) + the missing frame's reference.
    const PageState ok = loadInChromium(report, "?selftest");
    EXPECT_EQ(ok.attribute("data-state"), "ok") << ok.dom.substr(0, 2000);
    EXPECT_EQ(ok.attribute("data-images"), "7");
    EXPECT_EQ(ok.attribute("data-broken"), "0");
    EXPECT_EQ(ok.attribute("data-errors"), "0");
    EXPECT_EQ(ok.attribute("data-selftest"), "ok");

    // The check can fail: a broken image and a script error are both reported.
    std::string broken = page;
    const std::string uri = "data:image/png;base64,";
    broken.replace(broken.find(uri) + uri.size(), 8, "AAAAAAAA");
    broken.replace(broken.rfind("</body>"), 7, "<script>notAFunction();</script></body>");
    const fs::path brokenPage = dir / "broken.html";
    {
        std::ofstream out(brokenPage, std::ios::binary);
        out << broken;
    }
    const PageState bad = loadInChromium(brokenPage, "");
    EXPECT_EQ(bad.attribute("data-state"), "error");
    EXPECT_EQ(bad.attribute("data-broken"), "1");
    EXPECT_NE(bad.attribute("data-errors"), "0");
}

// What a golden-image test does on failure: compare folders, keep the diff images, write the
// report into the build folder.
TEST(DiffHtml, ApiComparesFoldersAndWritesTheReport) {
    const fs::path dir = freshDir("api");
    writePng(dir / "ref" / frameName(0), 24, 16, 3, 8, gradient);
    writePng(dir / "new" / frameName(0), 24, 16, 3, 8, [](int x, int y, int c) {
        return std::clamp(gradient(x, y, c) + noise(x, y, c, 20), 0, 255);
    });
    Thresholds t;
    t.fail = 0.016;  // Blender's render tests
    t.failPercent = 1;
    DiffOutputs outputs;
    outputs.diffImages = dir / "diff";
    outputs.keepDiffPng = true;
    const DiffResult result = compareFolders(dir / "ref", dir / "new", t, outputs);
    ASSERT_EQ(result.frames.size(), 1u);
    EXPECT_EQ(result.verdict(), Verdict::Fail);
    EXPECT_EQ(result.exitCode(), 2);
    EXPECT_FALSE(result.frames[0].diffPng.empty());
    EXPECT_EQ(result.frames[0].diffImage, dir / "diff" / frameName(0));
    EXPECT_TRUE(fs::exists(result.frames[0].diffImage));
    writeHtmlReport(result, dir / "report" / "index.html");
    const std::string page = slurp(dir / "report" / "index.html");
    std::size_t images = 0;
    for (std::size_t at = page.find("data:image/png;base64,"); at != std::string::npos;
         at = page.find("data:image/png;base64,", at + 1))
        ++images;
    EXPECT_EQ(images, 3u);  // reference, new, diff
    EXPECT_NE(summaryLine(result.frames[0]).find("FAIL"), std::string::npos);
    EXPECT_NE(overallLine(result).find("1 fail"), std::string::npos);
}
