// The default scene shows what the product is for: in the microscope's view of frames 0, 16, 32
// and 47 the light pipe's spot stands out from the darker fundus around it, and the
// vitrector's shadow is measured from the pixels, with the shadow study's own method, at a
// contrast of at least 0.3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include "tools/scene/EyeModel.h"
#include "tools/scene/Scene.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/VitreousField.h"
#include "tools/studies/PixelProjector.h"
#include "tools/studies/ShadowMeasurement.h"

namespace fs = std::filesystem;
using namespace vitreo;

namespace {

double linearFromSrgb(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Rec. 709 luminance of a pixel of an 8-bit sRGB RGBA render, from this test's own decoding.
double luminanceAt(const cv::Mat& rgba, int r, int c) {
    const cv::Vec4b p = rgba.at<cv::Vec4b>(r, c);
    return 0.2126 * linearFromSrgb(p[0] / 255.0) + 0.7152 * linearFromSrgb(p[1] / 255.0) +
           0.0722 * linearFromSrgb(p[2] / 255.0);
}

// The lamp's share of the luminance, sorted, over the pixels it lights at all (the fundus seen
// through the pupil): with the lamp minus without it.
std::vector<double> lampLuminances(const cv::Mat& lampOn, const cv::Mat& lampOff) {
    std::vector<double> y;
    for (int r = 0; r < lampOn.rows; ++r)
        for (int c = 0; c < lampOn.cols; ++c) {
            const double v = luminanceAt(lampOn, r, c) - luminanceAt(lampOff, r, c);
            if (v > 1e-3) y.push_back(v);
        }
    std::sort(y.begin(), y.end());
    return y;
}

}  // namespace

TEST(DefaultScene, ShowsTheLampsSpotAndTheVitrectorsShadow) {
    Scene scene = loadScene(fs::path(VITREO_SOURCE_DIR) / "scenes" / "default.json");
    const int width = scene.render.width, height = scene.render.height;
    SceneRenderer renderer(scene, render::GlBackend::OSMesa, width, height);
    Vitrectomy sim(scene);
    std::size_t vitrector = 0, pipe = 0;
    for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
        if (scene.instruments[i].kind == InstrumentKind::Vitrector) vitrector = i;
        if (scene.instruments[i].lamp) pipe = i;
    }
    ASSERT_TRUE(scene.instruments[pipe].lamp);
    for (const int frame : {0, 16, 32, 47}) {
        const FrameState state = sim.advanceTo(frame);
        const openvdb::FloatGrid::Ptr density = sim.density();
        const PixelProjector projector(renderer.camera(state.timeS), width, height,
                                       renderer.lens(state.timeS));
        StudyImages images;
        renderer.setInstrumentsVisible(true);
        renderer.setInstrumentShadows(true);
        images.full = renderer.renderFrame(density.get(), state.poses, state.timeS);
        renderer.setInstrumentShadows(false);
        images.noShadow = renderer.renderFrame(density.get(), state.poses, state.timeS);
        renderer.setInstrumentsVisible(false);
        images.noInstruments = renderer.renderFrame(density.get(), state.poses, state.timeS);
        LampSpec& lamp = *scene.instruments[pipe].lamp;
        const LampSpec on = lamp;
        lamp.intensityCd = 0.0;
        images.noLamp = renderer.renderFrame(density.get(), state.poses, state.timeS);
        lamp = on;

        const auto tipPx = projector.project(state.poses[vitrector].tipMm);
        ASSERT_TRUE(tipPx) << "frame " << frame;
        const ShadowMeasurement m =
            measureShadow(images, CueGeometry{projector, retinaRadiusMm(scene.eye), *tipPx,
                                              state.poses[vitrector].tipMm, &scene.eye});
        ASSERT_TRUE(m.ok) << "frame " << frame << ": " << m.failure;
        EXPECT_GE(m.contrast, 0.3) << "frame " << frame;

        // The spot: where the lamp lights the fundus, its brightest tenth at least three times
        // as bright as its darkest tenth (an even light would give about 1).
        const std::vector<double> y = lampLuminances(images.noInstruments, images.noLamp);
        ASSERT_GT(y.size(), 10000u) << "frame " << frame;
        const double dim = y[y.size() / 10], bright = y[y.size() * 9 / 10];
        EXPECT_GE(bright / dim, 3.0) << "frame " << frame;
        std::cout << "frame " << frame << ": shadow contrast " << m.contrast << ", gap " << m.gapPx
                  << " px, spot p90/p10 luminance " << bright / dim << "\n";
    }
}
