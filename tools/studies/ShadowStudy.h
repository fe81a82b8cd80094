// The shadow depth-cue study (`vitreo shadow-study`, issue 7): sweeps of scene parameters, each
// configuration applied to the study scene, the cue (the gap between the instrument's tip and
// the tip of its shadow, the penumbra, the contrast) predicted by geometry and measured from the
// pixels of renders with and without the instrument's shadow.
//
// Geometry (eye.md): a point lamp at height H over a flat retina, a tip at height h and a
// horizontal lamp-to-tip offset d give a gap g = d h / (H - h); a lamp of diameter D a penumbra
// of about D h / (H - h). Here the retina is the sphere of radius R about the eye's centre and the
// instrument is its mesh, so both are computed by casting rays instead.
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "render/Camera.h"
#include "render/Mesh.h"
#include "tools/Scene.h"

namespace vitreo {

// --- Parameters and sweeps -------------------------------------------------------------------

enum class StudyParam { TipHeight, LampDistance, LampAngle, ConeAngle, SourceSize, Gauge, Density };
constexpr int kStudyParamCount = 7;

struct StudyParamInfo {
    StudyParam param;
    const char* name;  // as written in --sweep and in study.csv
    const char* unit;  // "mm", "deg", "" (gauge number, scale)
    const char* help;
};
const StudyParamInfo& studyParamInfo(StudyParam p);
/// Looks a parameter up by name; nullopt when unknown.
std::optional<StudyParam> findStudyParam(const std::string& name);
/// "tip_height, lamp_distance, ..." for error messages and --help.
std::string studyParamNames();

/// One --sweep: NAME=FROM:TO:STEP (inclusive; STEP may be negative when TO < FROM), NAME=V1,V2,...
/// or NAME=V.
struct Sweep {
    StudyParam param;
    std::string text;  // as given, for messages
    std::vector<double> values;
};
/// Parses one --sweep. Throws UsageError naming it: unknown parameter, malformed numbers, an
/// empty range, a step of 0 or of the wrong sign, more than kMaxSweepValues values.
Sweep parseSweep(const std::string& text);
constexpr int kMaxSweepValues = 1000;
constexpr int kMaxConfigs = 10000;

/// Outer diameter (mm) of a needle gauge (eye.md: 20G 0.9, 23G 0.6, 25G 0.5, 27G 0.4; the rest
/// from the standard Stubs table, 18G-30G). nullopt for a gauge outside the table.
std::optional<double> gaugeDiameterMm(double gauge);
/// The gauge whose diameter is `mm` (nearest), for the default of the gauge parameter.
double gaugeForDiameter(double mm);

/// A value for every parameter.
using StudyValues = std::array<double, kStudyParamCount>;
inline double& at(StudyValues& v, StudyParam p) {
    return v[std::size_t(p)];
}
inline double at(const StudyValues& v, StudyParam p) {
    return v[std::size_t(p)];
}

/// What the parameters act on in a scene: the vitrector (whose tip height is swept) and the
/// light pipe carrying the lamp; the posterior pole P = (0, 0, -R) with the retina's inward
/// normal n = +z there; the retina point the lamp aims at and the side of its offset; and each
/// parameter's value as the scene has it (the default of parameters not swept).
struct StudySetup {
    Scene scene;
    std::size_t vitrector = 0, lightPipe = 0;
    double retinaRadiusMm = 0;
    Eigen::Vector3d pole, normal;
    Eigen::Vector3d lampAim;     // on the retina
    Eigen::Vector3d lampSide;    // unit, perpendicular to the aim's normal: toward the lamp
    double extinctionPerMm = 0;  // the scene's, scaled by `density`
    StudyValues defaults{};
};
/// Reads the study's handles from a scene. Throws InputError naming the scene when it has no
/// vitrector or no lamp.
StudySetup makeStudySetup(Scene scene);

struct StudyConfig {
    int index = 0;
    StudyValues values{};
};

/// The configurations of the sweeps: every combination, the first sweep varying fastest;
/// parameters not swept keep the scene's values. Throws UsageError for a parameter swept twice
/// or more than kMaxConfigs configurations.
std::vector<StudyConfig> expandSweeps(const StudySetup& setup, const std::vector<Sweep>& sweeps);

/// Checks a configuration before anything renders: the tip inside the eye and not into the
/// retina, the lamp inside the globe, angles and sizes in range, the tip and its shadow in view.
/// Throws UsageError naming the parameter and value (`what` names the sweep).
void validateConfig(const StudySetup& setup, const StudyConfig& config, int width, int height);

/// The scene of a configuration: the vitrector's tip at P + tip_height n pointing away from its
/// trocar, its diameter from the gauge, the lamp (light pipe tip) at lamp_distance from its aim,
/// lamp_angle off the normal there, pointing at it, its cone and source size, the gel's
/// extinction scaled by density.
void applyConfig(const StudySetup& setup, const StudyConfig& config, Scene& scene);

// --- Image geometry ---------------------------------------------------------------------------

/// World <-> pixel for one camera and image size. Pixel (column c, row r) covers
/// [c, c + 1) x [r, r + 1), rows top-down, so its centre is (c + 0.5, r + 0.5).
class PixelProjector {
public:
    PixelProjector(const render::Camera& camera, int width, int height);
    /// nullopt behind the camera.
    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;
    /// The point of the retina sphere (radius about the origin) seen through `px`: the far
    /// intersection of the camera ray, where the inner surface faces the camera.
    std::optional<Eigen::Vector3d> retinaPoint(const Eigen::Vector2d& px, double radiusMm) const;
    /// Geodesic distance (mm) on the retina between the points seen through two pixels.
    double retinaDistanceMm(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            double radiusMm) const;
    /// Millimetres on the retina per pixel around `px` (mean over the two image axes).
    double mmPerPx(const Eigen::Vector2d& px, double radiusMm) const;
    int width() const { return mWidth; }
    int height() const { return mHeight; }

private:
    Eigen::Matrix4d mClipFromWorld, mWorldFromClip;
    int mWidth, mHeight;
};

/// Where the ray from `from` through `through` leaves the sphere of `radiusMm` about the origin
/// (`from` inside the sphere). nullopt when `from` is outside or the ray is degenerate.
std::optional<Eigen::Vector3d> rayExitSphere(const Eigen::Vector3d& from,
                                             const Eigen::Vector3d& through, double radiusMm);

// --- Prediction -------------------------------------------------------------------------------

/// The cue as geometry predicts it for one configuration.
struct ShadowPrediction {
    // eye.md's point model: the ray from the lamp's centre through the tip's apex.
    Eigen::Vector2d apexPx{0, 0}, apexShadowPx{0, 0};
    double pointGapPx = 0, pointGapMm = 0;
    // The closest pair between the instrument's silhouette near its tip and the region where
    // more than half of the lamp's disc is hidden (its shadow's 50 % contour), from the tip
    // region's mesh, rays from points of the lamp's disc and the retina sphere.
    Eigen::Vector2d tipPx{0, 0}, shadowTipPx{0, 0};
    double gapPx = 0, gapMm = 0;
    double hardGapPx = 0;  // the same with a point lamp (hard shadow)
    double mmPerPx = 0;    // on the retina at the tip
};

/// Casts the instrument's tip region from the lamp onto the retina, for one configuration.
class ShadowPredictor {
public:
    /// `mesh`: the vitrector's mesh in its object frame; `scene`: the configured scene (see
    /// applyConfig) whose poses are those at time 0.
    ShadowPredictor(const StudySetup& setup, const Scene& scene, const render::Mesh& mesh,
                    const PixelProjector& projector, int lampSamples = 64);
    ShadowPrediction predict() const;
    /// The fraction of the lamp's disc seen from the retina point behind pixel position `px`
    /// past the instrument's tip region (1: lit, 0: umbra), and whether the silhouette hides it.
    double visibility(const Eigen::Vector2d& px) const;
    bool inSilhouette(const Eigen::Vector2d& px) const;
    /// The 10-90 % width (px) of the normalised profile of visibility() along a cross-section,
    /// as measureShadow takes it (see ShadowMeasurement::section*).
    double penumbraPx(const Eigen::Vector2d& centre, const Eigen::Vector2d& outward,
                      double halfLengthPx) const;
    /// eye.md's estimate D hs / (Hs - hs) (mm, across the lamp's rays) for the shaft point
    /// casting the shadow edge at `edgePx`, converted to pixels at the retina there.
    double penumbraFormulaPx(const Eigen::Vector2d& edgePx) const;

private:
    const StudySetup& mSetup;
    const PixelProjector& mProjector;
    Eigen::Vector3d mLamp, mApex, mAxis;  // lamp centre, tip apex, shaft axis (tip -> handle)
    double mSourceMm = 0;
    std::vector<Eigen::Vector3d> mBody;              // world points of the tip region (convex)
    std::vector<cv::Point2f> mSilhouette;            // hull, px
    std::vector<std::vector<cv::Point2f>> mShadows;  // hull per lamp sample, px
    std::vector<cv::Point2f> mHardShadow;            // hull from the lamp's centre
};

// --- Measurement ------------------------------------------------------------------------------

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

// --- Rows ---------------------------------------------------------------------------------------

/// One configuration's result: what goes into study.csv and the contact sheet.
struct StudyRow {
    StudyConfig config;
    std::string key;  // identifies the study setup (scene, size, values): resumed rows must match
    ShadowPrediction predicted;
    ShadowMeasurement measured;
    double penumbraPxPredicted = 0, penumbraPxFormula = 0;
    double mmPerPx = 0;
};
nlohmann::json toJson(const StudyRow& row);
StudyRow rowFromJson(const nlohmann::json& j);
/// The CSV header and one line per row (fixed precision, so reruns give identical bytes).
std::string csvHeader();
std::string csvLine(const StudyRow& row);

}  // namespace vitreo
