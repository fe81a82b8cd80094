// The shadow cue, measured from renders, against its geometric prediction on configurations
// the study's example never shows: 30 seeded random draws of the eye's radius, the lamp's
// position and angle, the instrument's angle and height, the camera's obliqueness and the gel's
// density. Measured and predicted follow one definition (tools/studies/ShadowMeasurement.h),
// so they must agree: the gap within 2 px or 0.05 mm and the foot-to-shadow distance within
// 0.05 mm or 2 px on every configuration, and every penumbra wider than 3 px within 20 % of
// the disc's exact width where the profile has a lit side (at least 28 of the 30; the others
// are printed with what they missed). On this seed the widest penumbra error is 11.6 %: the
// renderer's soft shadow averages 32 points of the disc, the prediction 64 other points, and
// gel in the shaft's shadow dims the lit side seen through it. VITREO_CUE_SEED=N draws another
// 30 configurations.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <random>

#include "core/Error.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/Scene.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/VitreousField.h"
#include "tools/studies/ShadowStudy.h"

namespace vitreo {
namespace {

constexpr int kWidth = 320, kHeight = 240, kConfigs = 30;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Draw {
    double globeMm, cameraTiltDeg, cameraAzimuthDeg, portTurnDeg, lampTurnDeg;
    StudyValues values;
};

Eigen::Vector3d turnedAboutZ(const Eigen::Vector3d& p, double deg) {
    return Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()) * p;
}

// The study scene with the eye, the camera and the instruments' approach changed.
Scene sceneOf(const Draw& d) {
    Scene scene = loadScene(std::filesystem::path(VITREO_SOURCE_DIR) / "scenes/shadow_study.json");
    const double scale = d.globeMm / scene.eye.globeDiameterMm;
    scene.eye.globeDiameterMm = d.globeMm;
    for (InstrumentSpec& t : scene.instruments) {
        for (PoseKey& k : t.keys) {
            k.tipMm *= scale;
            if (t.lamp) {
                k.tipMm = turnedAboutZ(k.tipMm, d.lampTurnDeg);
                k.direction = turnedAboutZ(k.direction, d.lampTurnDeg);
            }
        }
        if (t.portMm) *t.portMm = turnedAboutZ(*t.portMm * scale, d.portTurnDeg);
    }
    // The microscope tilted about its target: an oblique view of the pole.
    for (CameraKey& k : scene.camera) {
        k.targetMm *= scale;
        const Eigen::Vector3d axis = turnedAboutZ(Eigen::Vector3d::UnitX(), d.cameraAzimuthDeg);
        k.positionMm = k.targetMm + Eigen::AngleAxisd(d.cameraTiltDeg * M_PI / 180.0, axis) *
                                        (k.positionMm * 1.0 - k.targetMm);
    }
    return scene;
}

TEST(ShadowCueRandom, MeasuredAgreesWithPredictedOnThirtyRandomConfigurations) {
    const char* seedText = std::getenv("VITREO_CUE_SEED");
    std::mt19937 rng(seedText ? unsigned(std::atol(seedText)) : 20261224u);
    auto uniform = [&](double a, double b) {
        return a + (b - a) * (double(rng() >> 8) / double(1u << 24));
    };
    int tested = 0, drawn = 0, gapsRead = 0, complete = 0, penumbraChecked = 0, penumbraWithin = 0;
    double worstGapPx = 0, worstPenumbra = 0;
    while (tested < kConfigs) {
        ASSERT_LT(++drawn, 400) << "too few drawn configurations are valid";
        Draw d{};
        d.globeMm = uniform(21.5, 26.0);
        d.cameraTiltDeg = uniform(0.0, 20.0);
        d.cameraAzimuthDeg = uniform(0.0, 360.0);
        d.portTurnDeg = uniform(-35.0, 35.0);
        d.lampTurnDeg = uniform(-30.0, 30.0);
        const Scene scene = sceneOf(d);
        const StudySetup setup = makeStudySetup(scene);
        StudyConfig config{tested, setup.defaults};
        at(config.values, StudyParam::TipHeight) = uniform(0.3, 4.0);
        at(config.values, StudyParam::LampDistance) = uniform(6.0, 11.0);
        at(config.values, StudyParam::LampAngle) = uniform(10.0, 45.0);
        at(config.values, StudyParam::SourceSize) = uniform(0.2, 0.8);
        at(config.values, StudyParam::Density) = uniform(0.0, 2.0);
        try {
            validateConfig(setup, config, kWidth, kHeight);
        } catch (const UsageError&) {
            continue;  // out of view, or the lamp outside the globe: draw again
        }
        Scene work;
        applyConfig(setup, config, work);
        SceneRenderer renderer(work, render::GlBackend::OSMesa, kWidth, kHeight);
        const VitreousGrids gel = buildVitreous(work);
        const openvdb::FloatGrid* density =
            at(config.values, StudyParam::Density) > 0 ? gel.density.get() : nullptr;
        const std::vector<PoseKey> poses = posesAt(work, 0.0);
        StudyImages images;
        images.full = renderer.renderFrame(density, poses, 0.0);
        renderer.setInstrumentShadows(false);
        images.noShadow = renderer.renderFrame(density, poses, 0.0);
        renderer.setInstrumentsVisible(false);
        images.noInstruments = renderer.renderFrame(density, poses, 0.0);
        work.instruments[setup.lightPipe].lamp->intensityCd = 0.0;
        images.noLamp = renderer.renderFrame(density, poses, 0.0);

        const PixelProjector projector(renderer.camera(0.0), kWidth, kHeight, renderer.lens(0.0));
        const ShadowPredictor predictor(setup, work, renderer.instrumentMesh(setup.vitrector),
                                        projector);
        const ShadowPrediction p = predictor.predict();
        const ShadowMeasurement m = measureShadow(
            images, CueGeometry{projector, setup.retinaRadiusMm, p.apexPx,
                                poses[setup.vitrector].tipMm, &work.eye, p.apexShadowPx});
        char trace[256];
        std::snprintf(
            trace, sizeof trace,
            "config %d: globe %.2f mm, camera tilt %.1f deg, port %+.1f deg, lamp "
            "%+.1f deg, h %.2f mm, lamp %.2f mm at %.1f deg, source %.2f, density %.2f",
            tested, d.globeMm, d.cameraTiltDeg, d.portTurnDeg, d.lampTurnDeg,
            at(config.values, StudyParam::TipHeight), at(config.values, StudyParam::LampDistance),
            at(config.values, StudyParam::LampAngle), at(config.values, StudyParam::SourceSize),
            at(config.values, StudyParam::Density));
        SCOPED_TRACE(trace);
        ++tested;
        ASSERT_TRUE(std::isfinite(p.gapPx)) << "no predicted shadow";
        // The gap is read once the tip and the shadow are found; the penumbra needs an edge
        // with a lit side as well.
        const bool gapRead = m.silhouettePixels > 0 && m.shadowPixels > 0;
        if (!gapRead) {
            std::printf("%s\n  no gap: %s\n", trace, m.failure.c_str());
            continue;
        }
        ++gapsRead;
        const double gapTolPx = std::max(2.0, 0.05 / p.mmPerPx);
        EXPECT_NEAR(m.gapPx, p.gapPx, gapTolPx);
        EXPECT_NEAR(m.footToShadowMm, p.footToShadowMm, std::max(0.05, 2.0 * p.mmPerPx));
        worstGapPx = std::max(worstGapPx, std::abs(m.gapPx - p.gapPx));
        complete += m.ok ? 1 : 0;
        if (m.ok && p.penumbraPx > 3.0) {
            ++penumbraChecked;
            penumbraWithin += std::abs(m.penumbraPx - p.penumbraPx) <= 0.2 * p.penumbraPx ? 1 : 0;
            worstPenumbra = std::max(worstPenumbra, std::abs(m.penumbraPx / p.penumbraPx - 1));
        }
        std::printf(
            "%s\n  gap %.2f / %.2f px, foot to shadow %.3f / %.3f mm, penumbra %.2f / "
            "%.2f px (measured / predicted)%s%s\n",
            trace, m.gapPx, p.gapPx, m.footToShadowMm, p.footToShadowMm, m.ok ? m.penumbraPx : kNaN,
            p.penumbraPx, m.ok ? "" : ": ", m.failure.c_str());
    }
    std::printf(
        "%d configurations (%d drawn), gap read on %d, measured completely on %d: worst gap "
        "error %.2f px; %d penumbrae over 3 px, %d within 20 %%, worst %.1f %%\n",
        tested, drawn, gapsRead, complete, worstGapPx, penumbraChecked, penumbraWithin,
        100 * worstPenumbra);
    EXPECT_EQ(gapsRead, kConfigs);
    EXPECT_GE(complete, kConfigs - 2);
    EXPECT_EQ(penumbraWithin, penumbraChecked);
}

// The camera looks in through the globe's opening: the wall hides what lies behind it.
TEST(ShadowCueRandom, TheEyesWallHidesWhatTheOpeningDoesNotShow) {
    EyeSpec eye;
    eye.globeDiameterMm = 24.0;
    const double R = retinaRadiusMm(eye);
    const Eigen::Vector3d pole(0, 0, -R), above(0, 0, -R + 2);
    EXPECT_FALSE(eyeWallHides(eye, {0, 0, 30}, pole));   // straight down through the pupil
    EXPECT_FALSE(eyeWallHides(eye, {0, 0, 30}, above));  // a tip above the pole
    EXPECT_TRUE(eyeWallHides(eye, {25, 0, 0}, pole));    // from the side, through the sclera
    EXPECT_TRUE(eyeWallHides(eye, {0, 20, 12}, {0, -R * 0.9, -R * 0.3}));  // past the rim
    eye.cutaway = Eigen::Vector4d(1, 0, 0, 0);                             // the +x half cut away
    EXPECT_FALSE(eyeWallHides(eye, {25, 0, 0}, pole));
}

}  // namespace
}  // namespace vitreo
