// Reports of an image comparison (tools/imaging/ImageDiff.h): a JSON document and a self-contained
// HTML page with, per frame, reference, new and diff images side by side, a flip between
// reference and new, and the metrics, failures first.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tools/imaging/ImageDiff.h"

namespace vitreo::diff {

/// The machine-readable report: thresholds, per frame all metrics and the verdict, and the
/// overall verdict and exit code. Infinite values (PSNR of identical images, hard thresholds
/// left unset) are written as null.
nlohmann::json toJson(const DiffResult& result);

/// One line per frame, e.g. "FAIL  frame_0003.png  max 0.0627 (12, 40, G) mean ... flip 0.012".
std::string summaryLine(const FrameResult& frame);
/// "48 frames: 46 pass, 1 warn, 1 fail, 0 mismatch, 0 unreadable (1 missing) -> FAIL".
std::string overallLine(const DiffResult& result);

struct HtmlReportOptions {
    std::string title = "vitreo diff";
};

/// Writes the page, every image embedded as a base64 data URI (the reference and new files as
/// they are, the diff from FrameResult::diffPng or FrameResult::diffImage). The page's script
/// sets data-state="ok" on #vitreo-status once every image has loaded without error (or
/// "error"), and with "?selftest" in the URL also exercises the flip buttons and records the
/// outcome in data-selftest. Written atomically. Throws IoError.
void writeHtmlReport(const DiffResult& result, const std::filesystem::path& file,
                     const HtmlReportOptions& options = {});

}  // namespace vitreo::diff
