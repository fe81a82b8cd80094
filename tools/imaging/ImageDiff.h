// Image comparison for regression tests: the metrics and verdicts behind `vitreo diff`.
//
// Numeric metrics and thresholds follow OpenImageIO's `idiff` (channel values normalised to
// [0, 1]; a pixel fails when any channel differs by more than the threshold; an image fails
// when more than fail-percent of its pixels fail or any channel exceeds hard-fail). SSIM is
// Wang et al. 2004; the perceptual metric is LDR-FLIP, Andersson et al. 2020. Golden-image
// tests call compareFolders() and, on failure, writeHtmlReport() (tools/DiffReport.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vitreo::diff {

/// A decoded image: channel values normalised to [0, 1] (v / 255 or v / 65535), interleaved,
/// row-major, channels in R, G, B, A order: 1 = gray, 2 = gray + alpha, 3 = RGB, 4 = RGBA.
struct Image {
    int width = 0, height = 0, channels = 0;
    int bitDepth = 8;  ///< of the file: 8 or 16
    std::vector<float> values;

    float at(int x, int y, int c) const {
        return values[(static_cast<std::size_t>(y) * width + x) * channels + c];
    }
    bool hasAlpha() const { return channels == 2 || channels == 4; }
    /// Colour channels: all but alpha.
    int colourChannels() const { return hasAlpha() ? channels - 1 : channels; }
};

/// Reads an 8- or 16-bit PNG (or anything else OpenCV decodes). Throws IoError naming the file
/// when it is missing, unreadable or not a decodable image.
Image readImage(const std::filesystem::path& file);
/// Decodes an encoded image held in memory; `name` is used in the error message.
Image decodeImage(std::span<const unsigned char> bytes, const std::string& name);
/// Encodes 8-bit values (gray, RGB or RGBA, in that channel order) as a PNG.
std::vector<unsigned char> encodePng(int width, int height, int channels,
                                     std::span<const std::uint8_t> values);
/// Writes `bytes` to a temporary name beside `file`, then renames it, so a reader never sees a
/// partial file. Creates the parent folder. Throws IoError.
void writeFileAtomically(const std::filesystem::path& file, std::span<const unsigned char> bytes);

/// idiff's thresholds and defaults (any difference over 1e-6 fails). Differences are in
/// normalised channel units (1/255 is one 8-bit step); percentages of the pixel count.
struct Thresholds {
    static constexpr double kInf = std::numeric_limits<double>::infinity();
    double fail = 1e-6;
    double failPercent = 0;
    double hardFail = kInf;
    double warn = 1e-6;
    double warnPercent = 0;
    double hardWarn = kInf;
};

/// Per-image metrics. See compareImages() for the definitions.
struct Metrics {
    double maxError = 0;                        ///< largest |a - b| over all pixels and channels
    int maxX = -1, maxY = -1, maxChannel = -1;  ///< where (first in scan order), -1 if none
    double meanError = 0;  ///< mean |a - b| over all pixels and channels (idiff's)
    double rmsError = 0;   ///< sqrt of the mean (a - b)^2 over all pixels and channels
    double psnr = std::numeric_limits<double>::infinity();  ///< 20 log10(1 / rms), dB
    double ssim = 1;  ///< mean SSIM over colour channels (Wang et al. 2004)
    double flip = 0;  ///< mean LDR-FLIP error in [0, 1] (Andersson et al. 2020)
    std::int64_t pixels = 0;
    std::int64_t failPixels = 0;  ///< pixels with any channel's |a - b| > fail threshold
    std::int64_t warnPixels = 0;  ///< pixels with any channel's |a - b| > warn threshold

    double failPercent() const { return pixels ? 100.0 * failPixels / pixels : 0.0; }
    double warnPercent() const { return pixels ? 100.0 * warnPixels / pixels : 0.0; }
};

/// The outcome for one image pair; the values are `vitreo diff`'s exit codes, worst highest.
enum class Verdict { Pass = 0, Warn = 1, Fail = 2, Mismatch = 3, Unreadable = 4 };
const char* toString(Verdict v);  ///< "pass", "warn", "fail", "mismatch", "unreadable"

/// Viewing conditions for FLIP: pixels per degree of visual angle. The default is FLIP's
/// standard observer: a 0.7 m wide 3840-pixel monitor seen from 0.7 m, about 67 px/degree.
struct FlipViewing {
    double pixelsPerDegree = 0.7 * (3840.0 / 0.7) * 3.14159265358979323846 / 180.0;
};

/// All metrics of two images of equal size and channel count (checked by the caller; throws
/// std::invalid_argument otherwise). Every definition is over channel values in [0, 1]:
///   maxError, meanError, rmsError over all width*height*channels values (alpha included),
///   psnr = 20 log10(1 / rmsError) (infinite when identical), failPixels/warnPixels as idiff,
///   ssim and flip over colour channels only (alpha ignored; gray is compared as gray).
/// `flipMap`, when given, receives the per-pixel FLIP errors (width*height values).
Metrics compareImages(const Image& ref, const Image& test, const Thresholds& thresholds,
                      std::vector<float>* flipMap = nullptr, const FlipViewing& viewing = {});

/// idiff's decision: Fail when failPixels > failPercent% of the pixels or maxError > hardFail;
/// else Warn when warnPixels > warnPercent% or maxError > hardWarn; else Pass.
Verdict judge(const Metrics& m, const Thresholds& thresholds);

/// Mean SSIM of one channel pair (planes of width*height values in [0, 1]): Gaussian window
/// 11x11, sigma 1.5, K1 = 0.01, K2 = 0.03, L = 1 (the 8-bit definition with values / 255),
/// averaged over the valid region (no padding), as Wang et al.'s reference implementation.
double ssimPlane(const float* a, const float* b, int width, int height);
/// Mean SSIM over the colour channels of two images of the same shape.
double ssim(const Image& a, const Image& b);
/// The per-pixel LDR-FLIP error map (width*height values in [0, 1]) of the colour channels
/// (sRGB-encoded). Gray images are compared as gray RGB.
std::vector<float> flipErrorMap(const Image& ref, const Image& test,
                                const FlipViewing& viewing = {});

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
