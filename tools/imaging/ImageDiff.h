// Image comparison for regression tests: comparing two image files or two folders of PNG
// frames, the API behind `vitreo diff` and the golden-image tests.
//
// Numeric metrics and thresholds follow OpenImageIO's `idiff` (tools/imaging/ErrorMetrics.h,
// tools/imaging/Verdict.h); SSIM is Wang et al. 2004 (tools/imaging/Ssim.h); the perceptual
// metric is LDR-FLIP, Andersson et al. 2020 (tools/imaging/Flip.h). Golden-image tests call
// compareFolders() and, on failure, writeHtmlReport() (tools/imaging/DiffReport.h).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tools/imaging/ErrorMetrics.h"
#include "tools/imaging/NormalisedImage.h"
#include "tools/imaging/Verdict.h"

namespace vitreo::diff {

/// How the visible diff image is drawn.
enum class DiffStyle {
    Flip,  ///< the FLIP error map through the magma colour map (black = no visible difference)
    Abs,   ///< |ref - test| of the colour channels times `absScale`, clamped
};

/// What comparisons write besides their results.
struct DiffOutputs {
    /// Where diff images go: for an image pair a PNG file, for folders a folder (one PNG per
    /// frame, named as the frame). Empty: none written.
    std::filesystem::path diffImages;
    DiffStyle style = DiffStyle::Flip;
    double absScale = 1.0;
    /// Keep each frame's encoded diff PNG in FrameResult::diffPng (for the HTML report).
    bool keepDiffPng = false;
};

/// The result for one frame (an image pair, or a name present in only one folder).
struct FrameResult {
    std::string name;                       ///< file name of the frame
    std::filesystem::path reference, test;  ///< empty when the frame is missing on that side
    Verdict verdict = Verdict::Pass;
    std::string message;             ///< why, for mismatch / unreadable / missing frames
    std::optional<Metrics> metrics;  ///< when both images were read and match in shape
    int width = 0, height = 0, channels = 0, bitDepth = 0;  ///< of the reference when read
    std::filesystem::path diffImage;                        ///< the diff image written, if any
    std::vector<unsigned char> diffPng;                     ///< with DiffOutputs::keepDiffPng
    bool missing() const { return reference.empty() || test.empty(); }
};

/// The result of a comparison of two images or two folders.
struct DiffResult {
    std::filesystem::path reference, test;
    Thresholds thresholds;
    std::vector<FrameResult> frames;  ///< in file-name order
    Verdict verdict() const;          ///< the worst frame's (Pass when there are none)
    int exitCode() const { return static_cast<int>(verdict()); }
};

/// Compares two image files. Never throws for bad input: unreadable files give Unreadable,
/// different sizes or channel counts give Mismatch (with a message naming both shapes).
/// Throws IoError when a diff image cannot be written (its folder is created).
FrameResult compareFiles(const std::filesystem::path& ref, const std::filesystem::path& test,
                         const Thresholds& thresholds, const DiffOutputs& outputs = {});

/// Compares the PNG files of two folders, matched by file name (hidden files skipped). A frame
/// present on one side only fails with a message naming it. Frames are compared in parallel;
/// results do not depend on the thread count. Throws IoError when a folder cannot be listed.
DiffResult compareFolders(const std::filesystem::path& ref, const std::filesystem::path& test,
                          const Thresholds& thresholds, const DiffOutputs& outputs = {});

/// Dispatches on what the paths are: two files, two folders, or a file and a folder (the file
/// is compared with the file of the same name in the folder). A path that does not exist gives
/// one Unreadable frame.
DiffResult comparePaths(const std::filesystem::path& ref, const std::filesystem::path& test,
                        const Thresholds& thresholds, const DiffOutputs& outputs = {});

}  // namespace vitreo::diff
