// FLIP and SSIM against their reference implementations on what users compare: pairs made from
// rendered frames of the example scenes (blurred, noisy, more saturated, shifted, the next frame,
// the last frame; six pairs of each, at 320x240). The references come from NVIDIA's flip-evaluator
// and scikit-image, installed from PyPI into build/reference-venv (tests/reference/
// flip_reference.py); without a network the values stored in tests/reference/
// flip_reference.json are used for the same frames (the maps then go unchecked), as they are
// with VITREO_REFERENCE_OFFLINE=1.
//
// Tolerances, from the FLIP paper's reference being the definition: the mean within 1 % of
// flip-evaluator's, the per-pixel maps within 0.01 in the mean absolute difference, SSIM within
// 1e-4 of scikit-image's (float arithmetic and border handling are the only differences left).
//
// Regenerate the stored values (after an intended change of the renders or of a reference
// implementation's version) with
//     VITREO_WRITE_FLIP_REFERENCE=1 build/bin/vitreo_tests_reference
#include <gtest/gtest.h>

#include "RunVitreo.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "core/Hash.h"
#include "tools/common/ShellQuote.h"
#include "tools/imaging/Flip.h"
#include "tools/imaging/NormalisedImage.h"
#include "tools/imaging/Ssim.h"

namespace fs = std::filesystem;

namespace vitreo::diff {
namespace {

const fs::path kSource(VITREO_SOURCE_DIR);
const fs::path kStored = kSource / "tests" / "reference" / "flip_reference.json";

struct Pair {
    std::string name;
    fs::path reference, test;
};

// Deterministic noise in [-12, 12] from the pixel's coordinates (a hash, not a library RNG, so
// that the pairs are the same bytes on every machine).
int noiseAt(int x, int y, int c) {
    std::uint32_t h = std::uint32_t(x) * 73856093u ^ std::uint32_t(y) * 19349663u ^
                      std::uint32_t(c + 1) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return int(h % 25u) - 12;
}

cv::Mat noisy(const cv::Mat& bgr) {
    cv::Mat out = bgr.clone();
    for (int y = 0; y < out.rows; ++y)
        for (int x = 0; x < out.cols; ++x)
            for (int c = 0; c < 3; ++c) {
                auto& v = out.at<cv::Vec3b>(y, x)[c];
                v = cv::saturate_cast<uchar>(int(v) + noiseAt(x, y, c));
            }
    return out;
}

// Chroma scaled by 1.4 about each pixel's mean of R, G and B.
cv::Mat saturated(const cv::Mat& bgr) {
    cv::Mat out = bgr.clone();
    for (int y = 0; y < out.rows; ++y)
        for (int x = 0; x < out.cols; ++x) {
            cv::Vec3b& p = out.at<cv::Vec3b>(y, x);
            const double mean = (p[0] + p[1] + p[2]) / 3.0;
            for (int c = 0; c < 3; ++c)
                p[c] = cv::saturate_cast<uchar>(std::lround(mean + 1.4 * (p[c] - mean)));
        }
    return out;
}

// Two pixels to the right, the first columns repeating the edge.
cv::Mat shifted(const cv::Mat& bgr) {
    cv::Mat out;
    const cv::Mat m = (cv::Mat_<double>(2, 3) << 1, 0, 2, 0, 1, 0);
    cv::warpAffine(bgr, out, m, bgr.size(), cv::INTER_NEAREST, cv::BORDER_REPLICATE);
    return out;
}

cv::Mat blurred(const cv::Mat& bgr) {
    cv::Mat out;
    cv::GaussianBlur(bgr, out, cv::Size(0, 0), 1.5, 1.5, cv::BORDER_REFLECT_101);
    return out;
}

cv::Mat rgbFrame(const fs::path& png) {
    const cv::Mat rgba = cv::imread(png.string(), cv::IMREAD_COLOR);  // BGR, alpha dropped
    EXPECT_FALSE(rgba.empty()) << png;
    return rgba;
}

// Renders the frames the pairs are made of and writes the 36 pairs as 8-bit RGB PNGs.
std::vector<Pair> makePairs(const fs::path& dir, std::uint64_t& fingerprint) {
    std::vector<Pair> pairs;
    fingerprint = kFnv1aOffset;
    auto write = [&](const std::string& name, const cv::Mat& ref, const cv::Mat& test) {
        Pair p{name, dir / "pairs" / (name + "-ref.png"), dir / "pairs" / (name + "-test.png")};
        cv::imwrite(p.reference.string(), ref);
        cv::imwrite(p.test.string(), test);
        for (const cv::Mat* m : {&ref, &test})
            fingerprint = fnv1a(m->data, m->total() * m->elemSize(), fingerprint);
        pairs.push_back(p);
    };
    fs::create_directories(dir / "pairs");
    // The default scene for its first frames; the two 24-frame scenes also to their last frame
    // (the default's 48 frames would double the test's time for the same kind of pair).
    struct Sequence {
        const char* scene;
        int last;  // the last frame rendered; its pairs when it is the scene's last
        bool lastPairs;
    };
    for (const Sequence& q : {Sequence{"default", 2, false}, Sequence{"side_cutaway", 23, true},
                              Sequence{"membrane", 23, true}}) {
        const std::string s = q.scene;
        const fs::path out = dir / "frames" / s;
        const test::RunResult r = test::runVitreo(
            {"render", (kSource / "scenes" / (s + ".json")).string(), "--size", "320x240",
             "--frames", "0:" + std::to_string(q.last), "--quiet", "-o", out.string()});
        EXPECT_EQ(r.exitCode, 0) << r.err;
        char last[32];
        std::snprintf(last, sizeof last, "frame_%04d.png", q.last);
        const cv::Mat f0 = rgbFrame(out / "frame_0000.png"), f1 = rgbFrame(out / "frame_0001.png"),
                      f2 = rgbFrame(out / "frame_0002.png"), fl = rgbFrame(out / last);
        int i = 0;
        for (const cv::Mat* base : {&f0, &f1}) {
            const std::string n = s + "-" + std::to_string(i++);
            write("blur-" + n, *base, blurred(*base));
            write("noise-" + n, *base, noisy(*base));
            write("saturation-" + n, *base, saturated(*base));
            write("shift-" + n, *base, shifted(*base));
        }
        write("next-" + s + "-0", f0, f1);
        write("next-" + s + "-1", f1, f2);
        if (q.lastPairs)
            for (int k = 0; k < 3; ++k)
                write("last-" + s + "-" + std::to_string(k), k == 0 ? f0 : k == 1 ? f1 : f2, fl);
    }
    return pairs;
}

// The reference implementations' values for `pairs`, computed when the test runs (a virtual
// environment under the build tree, made on first use), or null when they cannot be installed.
nlohmann::json computeReference(const std::vector<Pair>& pairs, const fs::path& dir) {
    const fs::path venv = fs::path(VITREO_BINARY_DIR) / "reference-venv";
    const std::string python = (venv / "bin" / "python").string();
    if (!fs::exists(python)) {
        const test::RunResult made = test::runShell(
            "python3 -m venv " + shellQuote(venv.string()) + " && " + shellQuote(python) +
            " -m pip install -q flip-evaluator==1.7 scikit-image numpy");
        if (made.exitCode != 0) {
            fs::remove_all(venv);
            std::fprintf(stderr, "reference implementations not installed: %s\n", made.err.c_str());
            return nullptr;
        }
    }
    nlohmann::json list = nlohmann::json::array();
    for (const Pair& p : pairs)
        list.push_back(
            {{"name", p.name}, {"reference", p.reference.string()}, {"test", p.test.string()}});
    std::ofstream(dir / "pairs.json") << list.dump(1);
    const test::RunResult r = test::runShell(
        shellJoin({python, (kSource / "tests/reference/flip_reference.py").string(),
                   (dir / "pairs.json").string(), (dir / "reference.json").string()}));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return r.exitCode == 0 ? nlohmann::json::parse(std::ifstream(dir / "reference.json")) : nullptr;
}

std::vector<float> readMap(const std::string& file, std::size_t count) {
    std::vector<float> values(count);
    std::ifstream(file, std::ios::binary)
        .read(reinterpret_cast<char*>(values.data()), std::streamsize(count * sizeof(float)));
    return values;
}

TEST(FlipReference, AgreesWithFlipEvaluatorAndScikitImageOnRenderedFrames) {
    const fs::path dir = test::testOutputDir("flip-reference");
    std::uint64_t fingerprint = 0;
    const std::vector<Pair> pairs = makePairs(dir, fingerprint);
    ASSERT_EQ(pairs.size(), 36u);
    char hash[24];
    std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fingerprint));

    // VITREO_REFERENCE_OFFLINE=1 uses the stored values without trying to install anything.
    nlohmann::json reference =
        std::getenv("VITREO_REFERENCE_OFFLINE") ? nullptr : computeReference(pairs, dir);
    const bool live = !reference.is_null();
    if (!live) {
        reference = nlohmann::json::parse(std::ifstream(kStored));
        if (reference.value("pairs_fnv1a", "") != hash)
            GTEST_SKIP() << "no reference implementation could be installed, and the stored "
                            "values are for other frames (fingerprint "
                         << reference.value("pairs_fnv1a", "") << ", these " << hash << ")";
    }
    ASSERT_EQ(reference["pairs"].size(), pairs.size());

    nlohmann::json stored = {{"flip_evaluator", reference["flip_evaluator"]},
                             {"scikit_image", reference["scikit_image"]},
                             {"pairs_fnv1a", hash},
                             {"command",
                              "VITREO_WRITE_FLIP_REFERENCE=1 "
                              "build/bin/vitreo_tests_reference"},
                             {"pairs", nlohmann::json::array()}};
    std::printf("%-24s %9s %9s %7s %9s %9s %9s\n", "pair", "flip", "reference", "ratio", "map MAD",
                "ssim", "reference");
    for (std::size_t i = 0; i < pairs.size(); ++i) {
        const nlohmann::json& row = reference["pairs"][i];
        SCOPED_TRACE(pairs[i].name);
        ASSERT_EQ(row["name"], pairs[i].name);
        const Image a = readImage(pairs[i].reference), b = readImage(pairs[i].test);
        const std::vector<float> map = flipErrorMap(a, b);
        double mean = 0;
        for (float v : map) mean += v;
        mean /= double(map.size());
        const double ourSsim = ssim(a, b);
        const double refFlip = row["flip"], refSsim = row["ssim"];
        double mad = std::nan("");
        if (live) {
            const std::vector<float> refMap = readMap(row["flip_map"], map.size());
            mad = 0;
            for (std::size_t k = 0; k < map.size(); ++k) mad += std::abs(map[k] - refMap[k]);
            mad /= double(map.size());
            EXPECT_LE(mad, 0.01);
        }
        EXPECT_NEAR(mean, refFlip, 0.01 * refFlip);
        EXPECT_NEAR(ourSsim, refSsim, 1e-4);
        std::printf("%-24s %9.5f %9.5f %7.4f %9.2e %9.6f %9.6f\n", pairs[i].name.c_str(), mean,
                    refFlip, mean / refFlip, mad, ourSsim, refSsim);
        stored["pairs"].push_back({{"name", pairs[i].name}, {"flip", refFlip}, {"ssim", refSsim}});
    }
    if (live && std::getenv("VITREO_WRITE_FLIP_REFERENCE"))
        std::ofstream(kStored) << stored.dump(1) << "\n";
}

}  // namespace
}  // namespace vitreo::diff
