// The shadow depth cue measured from the pixels of four renders of one configuration: the gap
// between the instrument's tip and the tip of its shadow, the penumbra across the shadow's edge
// and the shadow's contrast. The prediction (ShadowPredictor.h) draws the same two images from
// geometry, the silhouette and the lamp's visibility, and reads them with the same readCue, so
// that measured and predicted follow one definition:
//   shadow tip   the end of the shadow (the lamp less than half visible, outside the
//                silhouettes) nearer where the lamp's centre casts the apex (or, unknown, the
//                instrument's tip: the end of its silhouette away from the image border), where
//                the shadow's centre line near that end (through its pixels' centroid within
//                1 mm of the end, along its axis there) leaves it; where the shaft hides the
//                shadow's tip, where the shadow comes out from behind it;
//   tip          the silhouette's pixel nearest the shadow's tip (the tip itself, unless the
//                shaft lies closer to the shadow);
//   gap          the image distance between their outlines (px: centre distance - 1, so 0 when
//                they touch); gap_mm the same scaled to the distance between the retina points
//                seen through the two pixels (for an oblique camera this includes the raised
//                tip's parallax); foot_to_shadow_mm on the retina from the tip's foot (the
//                retina point closest to the apex) to the point seen through the shadow's tip;
//   penumbra     the 10-90 % width of the visibility across the shadow's outer edge, between
//                the profile's local floor and ceiling at the edge: the median over five
//                sections 0.8-1.2 mm behind the shadow's tip.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <string>

#include "tools/scene/Scene.h"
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
    std::string failure;  // why not, when !ok
    Eigen::Vector2d tipPx{0, 0}, shadowTipPx{0, 0};
    Eigen::Vector2d tipEndPx{0, 0};  // the silhouette's end (the instrument's tip in the image)
    double gapPx = 0, gapMm = 0, footToShadowMm = 0;
    Eigen::Vector2d sectionCentre{0, 0}, sectionOutward{0, 0};  // penumbra cross-section
    double sectionHalfLengthPx = 0;
    Eigen::Vector2d edge10{0, 0}, edge90{0, 0};  // the 10 % and 90 % points of the outer edge
    double penumbraPx = 0, contrast = 0;
    int silhouettePixels = 0, shadowPixels = 0;
};

/// Lamp visibility per pixel (CV_32F): 1 - (Y_noShadow - Y_full) / (Y_noInstruments - Y_noLamp)
/// with linear luminance Y; NaN where the lamp's share of the light is below minLampShare.
cv::Mat lampVisibility(const StudyImages& images, double minLampShare);

/// The instruments' silhouette (CV_8U, 255 = drawn): where drawing them changes the image.
cv::Mat silhouetteMask(const StudyImages& images, int threshold);

/// Where the cue is read, and the tip's world position (for its foot on the retina).
struct CueGeometry {
    const PixelProjector& projector;
    double retinaRadiusMm;
    Eigen::Vector2d nearPx;    // a pixel near the tip: tells its silhouette from others'
    Eigen::Vector3d tipWorld;  // the tip's apex
    const EyeSpec* eye;        // its wall hides retina pixels from the camera (null: none)
    // Where the lamp's centre casts the apex (NaN: unknown): tells the shadow's tip end from its
    // other end where the view cuts the shadow short (the eye's wall, the lamp's cone, the
    // image's border), which can leave a piece nearly as close to the instrument's tip.
    Eigen::Vector2d apexShadowPx =
        Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
};

/// Reads the cue from a silhouette mask and a lamp-visibility image (NaN: not seen) by the
/// definitions above, counting only pixels that see the retina (not the eye's wall); contrast
/// stays 0 (it needs the renders).
ShadowMeasurement readCue(const cv::Mat& silhouette, const cv::Mat& visibility,
                          const CueGeometry& where, const MeasureSettings& settings = {});

/// Measures the cue from the pixels (readCue on the renders' silhouette and visibility), with
/// the shadow's contrast at the penumbra's cross-section.
ShadowMeasurement measureShadow(const StudyImages& images, const CueGeometry& where,
                                const MeasureSettings& settings = {});

}  // namespace vitreo
