// `vitreo diff A B`: compares two images or two PNG sequences with idiff-style thresholds and
// exit codes (0 pass, 1 warn, 2 fail, 3 size or channel mismatch, 4 unreadable file).
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/common/Cli.h"
#include "tools/imaging/DiffReport.h"
#include "tools/imaging/ImageDiff.h"

namespace vitreo {

namespace {

// The --json report. nlohmann::json refuses strings that are not UTF-8 (a file name can be any
// bytes); its exception is translated into the project's family here.
std::string jsonText(const diff::DiffResult& result) {
    try {
        return diff::toJson(result).dump(2);
    } catch (const nlohmann::json::exception& e) {
        throw ValueError(std::string("vitreo diff --json: cannot write the report: ") + e.what());
    }
}

}  // namespace

int runDiff(const Args& args) {
    namespace fs = std::filesystem;
    ArgParser p("vitreo diff",
                "Compare two images, or two folders of PNG frames matched by file name, with "
                "idiff's thresholds.\nErrors are absolute differences of channel values "
                "normalised to [0, 1] (one 8-bit step is 1/255).");
    p.positional("A", "reference image or folder")
        .positional("B", "new image or folder")
        .option({"--fail", "-fail"}, "T", "a pixel fails when any channel differs by more than T",
                "1e-6")
        .option({"--fail-percent", "-failpercent"}, "P",
                "the image fails when more than P% of its pixels fail", "0")
        .option({"--hard-fail", "-hardfail"}, "T",
                "the image fails when any channel differs by "
                "more than T (default: no limit)")
        .option({"--warn", "-warn"}, "T", "a pixel warns when any channel differs by more than T",
                "1e-6")
        .option({"--warn-percent", "-warnpercent"}, "P",
                "the image warns when more than P% of its pixels warn", "0")
        .option({"--hard-warn", "-hardwarn"}, "T",
                "the image warns when any channel differs by more than T (default: no limit)")
        .flag({"--json"}, "print a machine-readable report (all metrics, verdicts) on stdout")
        .option({"--diff-out", "-o"}, "PATH",
                "write diff images: a PNG for two images, a folder for two folders")
        .option({"--diff-style"}, "flip|abs",
                "diff image: the FLIP error map (magma colours) or the scaled absolute difference",
                "flip")
        .option({"--diff-scale"}, "S", "scale of the absolute difference with --diff-style abs",
                "1")
        .option({"--html"}, "REPORT.html",
                "write a self-contained HTML report (reference, new, diff; failures first)")
        .flag({"-q", "--quiet"}, "print nothing on stdout but --json's report")
        .epilog(
            "exit codes: 0 pass, 1 warning, 2 failure (also: a frame missing on one side),\n"
            "3 size or channel mismatch, 4 unreadable file; the worst frame decides.\n"
            "metrics: max / mean / RMS error and PSNR as idiff's (over all channels), SSIM\n"
            "(Wang et al. 2004, 11x11 Gaussian, sigma 1.5), LDR-FLIP (Andersson et al. 2020).\n\n"
            "example (Blender's render tests):\n"
            "  vitreo diff ref/ out/ --fail 0.016 --fail-percent 1 --html report.html\n");
    if (!p.parse(args)) return 0;

    diff::Thresholds t;
    t.fail = p.getDouble("--fail", 0, 1e30);
    t.failPercent = p.getDouble("--fail-percent", 0, 100);
    if (p.has("--hard-fail")) t.hardFail = p.getDouble("--hard-fail", 0, 1e30);
    t.warn = p.getDouble("--warn", 0, 1e30);
    t.warnPercent = p.getDouble("--warn-percent", 0, 100);
    if (p.has("--hard-warn")) t.hardWarn = p.getDouble("--hard-warn", 0, 1e30);

    diff::DiffOutputs outputs;
    const std::string style = p.get("--diff-style");
    if (style == "flip")
        outputs.style = diff::DiffStyle::Flip;
    else if (style == "abs")
        outputs.style = diff::DiffStyle::Abs;
    else
        throw UsageError("vitreo diff --diff-style: expected flip or abs, got '" + style + "'");
    outputs.absScale = p.getDouble("--diff-scale", 0, 1e9);
    const fs::path a = p.get("A"), b = p.get("B");
    if (auto out = p.find("--diff-out")) {
        outputs.diffImages = *out;
        std::error_code ec;
        const bool folders = fs::is_directory(a, ec) && fs::is_directory(b, ec);
        // An existing folder given for a single pair receives a file named as the frame.
        if (!folders && fs::is_directory(outputs.diffImages, ec))
            outputs.diffImages /= (fs::is_directory(b, ec) ? a : b).filename();
    }
    const auto html = p.find("--html");
    outputs.keepDiffPng = html.has_value();

    const diff::DiffResult result = diff::comparePaths(a, b, t, outputs);
    for (const diff::FrameResult& f : result.frames)
        if (f.verdict == diff::Verdict::Unreadable)
            std::cerr << "vitreo diff: " << f.message << "\n";
    if (html) diff::writeHtmlReport(result, *html);

    const bool quiet = p.has("--quiet");
    if (p.has("--json")) {
        std::cout << jsonText(result) << "\n";
    } else if (!quiet) {
        for (const diff::FrameResult& f : result.frames) std::cout << diff::summaryLine(f) << "\n";
        std::cout << diff::overallLine(result) << "\n";
    }
    return result.exitCode();
}

}  // namespace vitreo
