// The gel's gradient highlight has two paths through the march: with one lamp it is the
// in-scatter times the in-scatter texture's alpha (one fetch), with more lamps it has its own
// texture. A second lamp that gives no light must leave the picture as the one lamp makes it.
#include <opencv2/core.hpp>

#include "tests/render/RenderTestScene.h"
#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

RenderSettings settings() {
    RenderSettings rs;
    rs.width = 160;
    rs.height = 120;
    rs.shadowMapSize = 512;
    rs.lightVolumeMaxDim = 32;
    return rs;
}

Image render(const test::FullScene& scene, const Lights& lights, float specular) {
    Renderer r(test::sharedContext(), settings());
    scene.load(r);
    TransferFunction tf = scene.transfer;
    tf.specular = specular;
    r.setTransferFunction(tf);
    return r.render(scene.camera, lights);
}

double maxDifference(const Image& a, const Image& b) {
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    double worst = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &worst);
    return worst;
}

TEST(GelHighlight, OneLampInAlphaEqualsItsOwnTexture) {
    const test::FullScene scene(64);
    ASSERT_EQ(scene.lights.spots.size(), 1u);
    ASSERT_GT(scene.transfer.specular, 0.0f);
    Lights withDark = scene.lights;
    SpotLight dark = scene.lights.spots[0];
    dark.position += Eigen::Vector3f(1.0f, 0.0f, 0.0f);
    dark.intensity = 0.0f;
    withDark.spots.push_back(dark);

    const Image one = render(scene, scene.lights, scene.transfer.specular);
    const Image two = render(scene, withDark, scene.transfer.specular);
    const Image none = render(scene, scene.lights, 0.0f);
    test::writePng(test::outputPath("gel_highlight_one_lamp.png"), one);  // for a look
    // The highlight shows, so that the comparison below can fail...
    EXPECT_GE(maxDifference(one, none), 20.0);
    // ...the dark lamp changes nothing else...
    EXPECT_LE(maxDifference(none, render(scene, withDark, 0.0f)), 1.0);
    // ...and both paths give the highlight within 2/255: its size is interpolated as itself
    // on both, its colour taken from the in-scatter's on the one-lamp path (the same light
    // reaching the voxel, so the same colour but for rounding). Interpolating a ratio to the
    // in-scatter instead (a product of two trilinear fetches) gave 18/255 here.
    EXPECT_LE(maxDifference(one, two), 2.0);
}

}  // namespace
}  // namespace vitreo::render
