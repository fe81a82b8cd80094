// Empty-space skipping changes no pixel: the full scene, with its gel cut away over a box whose
// faces fall inside occupancy blocks, rendered with the occupancy grid's 8-voxel blocks (the
// march skips the empty blocks before and after the gel along each ray) and with one block
// spanning the whole volume (nothing skipped) gives the same 8-bit image within 1/255, and so
// no seam where blocks meet.
#include "tests/render/RenderTestScene.h"
#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

TEST(EmptySpace, SkippingEqualsMarchingEveryStep) {
    test::FullScene scene(96);
    // A clear pocket (a vitrectomy's cut) from voxel 21 to 70 along x and y, 13 to 60 along z:
    // its faces cross the 8-voxel blocks.
    for (int z = 13; z < 60; ++z)
        for (int y = 21; y < 70; ++y)
            for (int x = 21; x < 70; ++x) scene.gel.at(x, y, z) = 0.0f;
    cv::Mat images[2];
    for (int k = 0; k < 2; ++k) {
        RenderSettings rs;
        rs.width = 160;
        rs.height = 120;
        rs.occupancyBlock = k == 0 ? 8 : 4096;
        Renderer r(test::sharedContext(), rs);
        scene.load(r);
        images[k] = r.render(scene.camera, scene.lights);
    }
    cv::Mat diff;
    cv::absdiff(images[0], images[1], diff);
    double most = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &most);
    EXPECT_LE(most, 1.0) << "8-bit levels";
}

}  // namespace
}  // namespace vitreo::render
