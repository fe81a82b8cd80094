// vitreo diff against OpenImageIO's idiff on the same image pairs (skipped when idiff is not
// installed).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include "tests/tools/RunVitreo.h"
#include "tests/tools/imaging/DiffTestImages.h"
#include "tools/imaging/DiffReport.h"
#include "tools/imaging/ImageDiff.h"

namespace fs = std::filesystem;
using namespace vitreo::diff;
using namespace vitreo::test;
using vitreo::shellQuote;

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
