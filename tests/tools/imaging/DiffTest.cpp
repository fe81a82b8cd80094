// vitreo diff: metrics with known answers, idiff's threshold semantics and exit codes, folders,
// diff images and the JSON report. The peers are in DiffIdiffTest.cpp (OpenImageIO's idiff) and
// DiffHtmlTest.cpp (the HTML report in headless Chromium).
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/Error.h"
#include "tests/tools/RunVitreo.h"
#include "tests/tools/imaging/DiffTestImages.h"
#include "tools/imaging/DiffReport.h"
#include "tools/imaging/ImageDiff.h"

namespace fs = std::filesystem;
using namespace vitreo::diff;
using namespace vitreo::test;

namespace {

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
    // 8 frames of a 640x480 sequence, well under a second each. The budget is in CPU seconds of
    // all threads, so that other processes on the cores (or a sanitised build) measures the work,
    // not the waiting.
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
