// The numbers of an image comparison: idiff's numeric error metrics (OpenImageIO's idiff
// documentation: channel values normalised to [0, 1], a pixel fails or warns when any channel
// differs by more than the threshold), with SSIM (tools/imaging/Ssim.h) and LDR-FLIP
// (tools/imaging/Flip.h) beside them.
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "tools/imaging/Flip.h"
#include "tools/imaging/NormalisedImage.h"

namespace vitreo::diff {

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

/// All metrics of two images of equal size and channel count (checked by the caller; throws
/// ValueError otherwise). Every definition is over channel values in [0, 1]:
///   maxError, meanError, rmsError over all width*height*channels values (alpha included),
///   psnr = 20 log10(1 / rmsError) (infinite when identical), failPixels/warnPixels as idiff,
///   ssim and flip over colour channels only (alpha ignored; gray is compared as gray).
/// `flipMap`, when given, receives the per-pixel FLIP errors (width*height values).
Metrics compareImages(const Image& ref, const Image& test, const Thresholds& thresholds,
                      std::vector<float>* flipMap = nullptr, const FlipViewing& viewing = {});

}  // namespace vitreo::diff
