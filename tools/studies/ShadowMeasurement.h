// The shadow depth cue measured from the pixels of four renders of one configuration: the gap
// between the instrument's tip and the tip of its shadow, the penumbra across the shadow's edge
// and the shadow's contrast.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "tools/studies/PixelProjector.h"

namespace vitreo {

/// The four renders of a configuration (CV_8UC4 sRGB): everything; instruments without
/// shadows; instruments hidden; instruments hidden and the lamp off.
struct StudyImages {
    cv::Mat full, noShadow, noInstruments, noLamp;
};

/// Thresholds of the measurement.
struct MeasureSettings {
    int silhouetteThreshold =
        12;  // max channel difference (8 bit) between noShadow and noInstruments
    double shadowVisibility = 0.5;  // lamp visibility below which a pixel is in shadow
    double tipRegionMm = 1.5;       // silhouette and shadow within this of their tips
    double sectionBehindMm = 1.0;   // penumbra cross-section this far behind the shadow's tip
    double minLampShare = 0.1;      // ignore pixels where the lamp gives less than this share
};

struct ShadowMeasurement {
    bool ok = false;
    std::string failure;                             // why not, when !ok
    Eigen::Vector2d tipPx{0, 0}, shadowTipPx{0, 0};  // the closest pair
    double gapPx = 0, gapMm = 0;
    Eigen::Vector2d sectionCentre{0, 0}, sectionOutward{0, 0};  // penumbra cross-section
    double sectionHalfLengthPx = 0;
    Eigen::Vector2d edge10{0, 0}, edge90{0, 0};  // the 10 % and 90 % points of the outer edge
    double penumbraPx = 0, contrast = 0;
    int silhouettePixels = 0, shadowPixels = 0;
};

/// Lamp visibility per pixel (CV_32F): 1 - (Y_noShadow - Y_full) / (Y_noInstruments - Y_noLamp)
/// with linear luminance Y; NaN where the lamp's share of the light is below minLampShare.
cv::Mat lampVisibility(const StudyImages& images, double minLampShare);

/// Measures the cue from the pixels. `nearPx`: a pixel near the instrument's tip, to tell its
/// silhouette from other instruments' (the light pipe).
ShadowMeasurement measureShadow(const StudyImages& images, const PixelProjector& projector,
                                double retinaRadiusMm, const Eigen::Vector2d& nearPx,
                                const MeasureSettings& settings = {});

}  // namespace vitreo
