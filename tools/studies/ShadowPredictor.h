// The shadow depth cue as geometry predicts it: the instrument's tip region cast from points of
// the lamp's disc onto the retina sphere, seen through the study's camera.
//
// scenes/README.md gives the flat-retina model: a point lamp at height H, a tip at height h and a
// horizontal lamp-to-tip offset d give a gap g = d h / (H - h); a lamp of diameter D a penumbra
// of about D h / (H - h). Here the retina is the sphere of radius R about the eye's centre and
// the instrument is its mesh, so both are computed by casting rays instead.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "render/Mesh.h"
#include "tools/scene/Scene.h"
#include "tools/studies/PixelProjector.h"
#include "tools/studies/StudySetup.h"

namespace vitreo {

/// The cue as geometry predicts it for one configuration.
struct ShadowPrediction {
    // The point model of scenes/README.md: the ray from the lamp's centre through the tip's apex.
    Eigen::Vector2d apexPx{0, 0}, apexShadowPx{0, 0};
    double pointGapPx = 0, pointGapMm = 0;
    // The cue by the measurement's definitions (ShadowMeasurement.h), read from the silhouette
    // of the instrument's mesh and the lamp's visibility from points of its disc past the tip
    // region onto the retina sphere.
    Eigen::Vector2d tipPx{0, 0}, shadowTipPx{0, 0}, tipEndPx{0, 0};
    double gapPx = 0, gapMm = 0, footToShadowMm = 0;
    double penumbraPx = 0;
    Eigen::Vector2d penumbraEdgePx{0, 0};  // the middle of the penumbra's 10-90 % span
    // The closest approach of the tip region's silhouette and its shadow from a point lamp.
    double hardGapPx = 0;
    double mmPerPx = 0;  // on the retina at the tip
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
    /// The estimate D hs / (Hs - hs) of scenes/README.md (mm, across the lamp's rays) for the
    /// shaft point casting the shadow edge at `edgePx`, converted to pixels at the retina there.
    double penumbraFormulaPx(const Eigen::Vector2d& edgePx) const;

private:
    std::vector<cv::Point2f> shadowHull(const Eigen::Vector3d& from) const;
    /// Sets the prediction's cue: readCue on the silhouette and visibility geometry draws.
    void readPredictedCue(ShadowPrediction& p) const;

    const StudySetup& mSetup;
    const PixelProjector& mProjector;
    Eigen::Vector3d mLamp, mApex, mAxis;  // lamp centre, tip apex, shaft axis (tip -> handle)
    double mSourceMm = 0;
    std::vector<Eigen::Vector3d> mBody;              // world points of the tip region (convex)
    std::vector<cv::Point2f> mSilhouette;            // hull of the tip region, px
    std::vector<cv::Point2f> mWholeSilhouette;       // hull of the whole instrument, px
    std::vector<std::vector<cv::Point2f>> mShadows;  // hull per lamp sample, px
    std::vector<cv::Point2f> mHardShadow;            // hull from the lamp's centre
};

}  // namespace vitreo
