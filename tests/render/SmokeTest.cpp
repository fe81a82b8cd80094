// The minimal path: a context, a ray-marched sphere of gel, a PNG.
#include <filesystem>

#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

TEST(Smoke, ContextIsGl45Core) {
    const std::string d = test::sharedContext().description();
    EXPECT_NE(d.find("4.5"), std::string::npos) << d;
}

TEST(Smoke, SphereOfGelToPng) {
    RenderSettings rs;
    rs.width = 96;
    rs.height = 72;
    Renderer r(test::sharedContext(), rs);
    VolumeData v = test::centredVolume({32, 32, 32}, 0.25f, 0.0f);
    for (int z = 0; z < 32; ++z)
        for (int y = 0; y < 32; ++y)
            for (int x = 0; x < 32; ++x)
                if ((Eigen::Vector3f(x, y, z) - Eigen::Vector3f::Constant(15.5f)).norm() < 12.0f)
                    v.at(x, y, z) = 1.0f;
    r.setVolume(&v);
    TransferFunction tf;
    tf.absorption = {0.2f, 0.2f, 0.2f};
    tf.scattering = {0.8f, 0.6f, 0.4f};
    r.setTransferFunction(tf);
    Lights lights;
    lights.directionals.push_back(DirectionalLight{});
    const Image img = r.render(Camera::lookAt({0, 0, 20}, {0, 0, 0}, {0, 1, 0}, 30.0f), lights);
    ASSERT_EQ(img.type(), CV_8UC4);
    EXPECT_GT(test::alphaAt(img, 48, 36), 0.5f);
    EXPECT_EQ(test::alphaAt(img, 0, 0), 0.0f);
    const std::string path = std::string(VITREO_BINARY_DIR) + "/test-output/smoke_sphere.png";
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    ASSERT_TRUE(test::writePng(path, img));
    EXPECT_TRUE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace vitreo::render
