// Identical bytes across runs and across llvmpipe thread counts; OSMesa vs EGL within 1/255;
// shadow maps and light volumes kept from the last frame only while what they depend on holds.
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "tests/render/RenderTestScene.h"
#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

RenderSettings smallSettings() {
    RenderSettings rs;
    rs.width = 96;
    rs.height = 72;
    rs.shadowMapSize = 512;
    rs.lightVolumeMaxDim = 24;
    return rs;
}

Image renderScene(GlContext& ctx) {
    test::FullScene scene(48);
    Renderer r(ctx, smallSettings());
    scene.load(r);
    return r.render(scene.camera, scene.lights);
}

bool bytesEqual(const Image& a, const Image& b) {
    return a.total() == b.total() && a.elemSize() == b.elemSize() &&
           std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

std::string outputDir() {
    const std::string dir = std::string(VITREO_BINARY_DIR) + "/test-output";
    std::filesystem::create_directories(dir);
    return dir;
}

std::string readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Determinism, IdenticalBytesAcrossRuns) {
    const Image a = renderScene(test::sharedContext());
    const Image b = renderScene(test::sharedContext());
    test::writePng(outputDir() + "/full_scene_96x72.png", a);  // for a look
    ASSERT_EQ(a.total() * a.elemSize(), b.total() * b.elemSize());
    EXPECT_EQ(0, std::memcmp(a.data, b.data, a.total() * a.elemSize()));
}

// A second camera on the same scene keeps the shadow maps and light volumes, and its image is
// the bytes a fresh renderer makes; moving the lamp redoes both; the same gel uploaded again
// keeps them, a changed gel redoes the light volumes alone.
TEST(Determinism, KeptLightingEqualsLightingMadeAgain) {
    test::FullScene scene(48);
    Camera other = scene.camera;
    other.eye += Eigen::Vector3f(1.5f, 0.0f, 0.0f);  // the stereo microscope's other eye
    Renderer fresh(test::sharedContext(), smallSettings());
    scene.load(fresh);
    const Image expected = fresh.render(other, scene.lights);
    EXPECT_FALSE(fresh.lastFrameStats().shadowMapsReused);
    EXPECT_FALSE(fresh.lastFrameStats().lightVolumesReused);

    Renderer r(test::sharedContext(), smallSettings());
    scene.load(r);
    r.render(scene.camera, scene.lights);
    const Image kept = r.render(other, scene.lights);
    EXPECT_TRUE(r.lastFrameStats().shadowMapsReused);
    EXPECT_TRUE(r.lastFrameStats().lightVolumesReused);
    EXPECT_TRUE(bytesEqual(kept, expected));

    Lights moved = scene.lights;
    moved.spots.at(0).position += Eigen::Vector3f(0.5f, 0.0f, 0.0f);
    r.render(other, moved);
    EXPECT_FALSE(r.lastFrameStats().shadowMapsReused);
    EXPECT_FALSE(r.lastFrameStats().lightVolumesReused);
    r.render(other, moved);
    EXPECT_TRUE(r.lastFrameStats().lightVolumesReused);
    r.setVolume(&scene.gel);
    r.render(other, moved);
    EXPECT_TRUE(r.lastFrameStats().shadowMapsReused);
    EXPECT_TRUE(r.lastFrameStats().lightVolumesReused);
    VolumeData denser = scene.gel;
    for (float& v : denser.density) v *= 1.5f;
    r.setVolume(&denser);
    r.render(other, moved);
    EXPECT_TRUE(r.lastFrameStats().shadowMapsReused);
    EXPECT_FALSE(r.lastFrameStats().lightVolumesReused);
}

// Where only part of the gel changes (a cut, the vitrector's suction) under the same lamp and
// casters, only the light voxels whose rays towards the lamp cross the change are made again:
// the frame is the bytes a fresh renderer makes of the changed gel, over a sequence of changes
// (each between two uploads, or two before one frame), and it differs from the last frame.
TEST(Determinism, PartlyRemadeLightVolumesEqualLightVolumesMadeAgain) {
    test::FullScene scene(48);
    Renderer r(test::sharedContext(), smallSettings());
    scene.load(r);
    Image last = r.render(scene.camera, scene.lights);
    VolumeData gel = scene.gel;
    // Blocks of 6^3 voxels made denser: in the middle, towards the lamp, off to one side, and
    // on the grid's first and last layers (the density records pad the grid beyond them).
    const Eigen::Vector3i corners[] = {{21, 21, 21}, {30, 28, 26}, {8, 30, 20},
                                       {36, 10, 30}, {20, 18, 0},  {18, 22, 42}};
    for (int k = 0; k < 6; ++k) {
        for (int z = 0; z < 6; ++z)
            for (int y = 0; y < 6; ++y)
                for (int x = 0; x < 6; ++x) {
                    const Eigen::Vector3i v = corners[k] + Eigen::Vector3i(x, y, z);
                    gel.at(v.x(), v.y(), v.z()) += 0.8f;
                }
        r.setVolume(&gel);
        if (k == 2) continue;  // two changes before the next frame
        const Image partial = r.render(scene.camera, scene.lights);
        EXPECT_TRUE(r.lastFrameStats().lightVolumesPartial) << k;
        EXPECT_TRUE(r.lastFrameStats().shadowMapsReused) << k;
        Renderer fresh(test::sharedContext(), smallSettings());
        scene.load(fresh);
        fresh.setVolume(&gel);
        const Image expected = fresh.render(scene.camera, scene.lights);
        EXPECT_FALSE(fresh.lastFrameStats().lightVolumesPartial);
        EXPECT_TRUE(bytesEqual(partial, expected)) << k;
        EXPECT_FALSE(bytesEqual(partial, last)) << k;
        last = partial;
    }
}

// A gel updated in place where it changed, its first or last layer included (the density
// records pad the grid beyond them, render/impl/DensityRecords.h), is the bytes a fresh
// renderer makes of it: a slab seen face on, so that the rays cross both faces.
TEST(Determinism, UpdatedInPlaceEqualsUploadedAfreshOnTheGridsFaces) {
    RenderSettings rs;
    rs.width = 64;
    rs.height = 48;
    TransferFunction tf;
    tf.absorption = Eigen::Vector3f(0.6f, 0.7f, 0.8f);
    tf.scattering = Eigen::Vector3f::Zero();
    const Camera camera = Camera::lookAt({0.3f, 0.2f, 12}, {0, 0, 0}, {0, 1, 0}, 12.0f);
    VolumeData gel = test::centredVolume({24, 24, 8}, 0.25f, 1.0f);
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 24; ++y)
            for (int x = 0; x < 24; ++x)
                gel.at(x, y, z) = 0.5f + 0.05f * float((x * 7 + y * 3 + z) % 11);
    Renderer r(test::sharedContext(), rs);
    r.setTransferFunction(tf);
    r.setVolume(&gel);
    Image last = r.renderLinear(camera, Lights{});
    for (int layer : {0, 7, 3}) {
        for (int y = 4; y < 20; ++y)
            for (int x = 4; x < 20; ++x) gel.at(x, y, layer) += 1.5f;
        r.setVolume(&gel);
        const Image updated = r.renderLinear(camera, Lights{});
        Renderer fresh(test::sharedContext(), rs);
        fresh.setTransferFunction(tf);
        fresh.setVolume(&gel);
        EXPECT_TRUE(bytesEqual(updated, fresh.renderLinear(camera, Lights{}))) << layer;
        EXPECT_FALSE(bytesEqual(updated, last)) << layer;
        last = updated;
    }
}

// Run by IdenticalBytesAcrossThreadCounts in a child process (LP_NUM_THREADS must be set
// before llvmpipe starts); writes the frame to $VITREO_DETERMINISM_OUT.
TEST(Determinism, DISABLED_WriteFrame) {
    const char* out = std::getenv("VITREO_DETERMINISM_OUT");
    ASSERT_NE(out, nullptr);
    auto ctx = createGlContext(GlBackend::OSMesa);
    ASSERT_TRUE(test::writePng(out, renderScene(*ctx)));
}

TEST(Determinism, IdenticalBytesAcrossThreadCounts) {
    const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    std::string files[2];
    for (int threads : {1, 2}) {
        files[threads - 1] = outputDir() + "/determinism_lp" + std::to_string(threads) + ".png";
        std::filesystem::remove(files[threads - 1]);
        const std::string cmd = "LP_NUM_THREADS=" + std::to_string(threads) +
                                " VITREO_DETERMINISM_OUT='" + files[threads - 1] + "' '" + self +
                                "' --gtest_also_run_disabled_tests "
                                "--gtest_filter=Determinism.DISABLED_WriteFrame > /dev/null 2>&1";
        ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    const std::string a = readBytes(files[0]), b = readBytes(files[1]);
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << files[0] << " and " << files[1] << " differ";
}

TEST(Backends, OsMesaAndEglAgreeWithin1Of255) {
    std::string why;
    if (!isGlBackendAvailable(GlBackend::EGL, &why))
        GTEST_SKIP() << "EGL (surfaceless or device) is not available here: " << why;
    const Image a = renderScene(test::sharedContext());
    Image b;
    {
        auto egl = createGlContext(GlBackend::EGL);
        b = renderScene(*egl);
    }
    test::sharedContext().makeCurrent();
    cv::Mat diff;
    cv::absdiff(a, b, diff);
    double maxDiff = 0;
    cv::minMaxLoc(diff.reshape(1), nullptr, &maxDiff);
    EXPECT_LE(maxDiff, 1.0);
}

}  // namespace
}  // namespace vitreo::render
