// Beer-Lambert through a homogeneous slab, camera perpendicular: alpha = 1 - exp(-sigma L),
// and compositing of an opaque quad inside the slab (only the gel in front of it counts).
#include <cmath>

#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

constexpr int kW = 64, kH = 48;

// A slab 24 x 24 x n voxels of 0.25 mm (n * 0.25 mm thick along z), centred on the origin.
VolumeData slab(int n) {
    return test::centredVolume({24, 24, n}, 0.25f, 1.0f);
}

Camera topCamera() {
    return Camera::lookAt({0, 0, 12}, {0, 0, 0}, {0, 1, 0}, 10.0f);
}

float centreAlpha(const Image& linear) {
    // The four pixels around the image centre (rays within 0.1 degree of the axis).
    float sum = 0;
    for (int y = kH / 2 - 1; y <= kH / 2; ++y)
        for (int x = kW / 2 - 1; x <= kW / 2; ++x) sum += linear.at<cv::Vec4f>(y, x)[3];
    return sum / 4.0f;
}

class BeerLambert : public ::testing::TestWithParam<float> {};

TEST_P(BeerLambert, SlabAlphaMatchesExponential) {
    RenderSettings rs;
    rs.width = kW;
    rs.height = kH;
    rs.stepVoxels = GetParam();
    Renderer r(test::sharedContext(), rs);
    for (auto [n, sigma] : {std::pair{8, 0.5f}, std::pair{20, 0.5f}, std::pair{12, 1.5f}}) {
        const VolumeData v = slab(n);
        r.setVolume(&v);
        TransferFunction tf;
        tf.absorption = Eigen::Vector3f::Constant(sigma);
        tf.scattering = Eigen::Vector3f::Zero();
        r.setTransferFunction(tf);
        const Image img = r.renderLinear(topCamera(), Lights{});
        const float thicknessMm = 0.25f * float(n);
        const float expected = 1.0f - std::exp(-sigma * thicknessMm);
        EXPECT_NEAR(centreAlpha(img), expected, 0.01f)
            << "n = " << n << ", sigma = " << sigma << ", step = " << GetParam();
        // The 8-bit image carries the same alpha (linear), to rounding.
        const Image img8 = r.render(topCamera(), Lights{});
        EXPECT_NEAR(test::alphaAt(img8, kW / 2, kH / 2), expected, 0.01f);
    }
}

INSTANTIATE_TEST_SUITE_P(Steps, BeerLambert, ::testing::Values(1.0f, 0.37f));

TEST(Compositing, OpaqueQuadInsideSlabShowsOnlyTheGelInFront) {
    RenderSettings rs;
    rs.width = kW;
    rs.height = kH;
    Renderer r(test::sharedContext(), rs);
    const int n = 16;  // 4 mm thick: z in [-2, 2] mm
    const VolumeData v = slab(n);
    r.setVolume(&v);
    const float sigma = 0.6f;
    TransferFunction tf;
    tf.absorption = Eigen::Vector3f::Constant(sigma);
    tf.scattering = Eigen::Vector3f::Zero();
    r.setTransferFunction(tf);
    const Mesh quad = makeQuad(20.0f);
    Lights lights;  // ambient only: the quad shows its base colour, unshadowed
    lights.ambient.intensity = 1.0f;
    const Eigen::Vector3f base(0.8f, 0.5f, 0.2f);
    for (float zQuad : {1.0f, -0.5f, -1.5f}) {
        MeshInstance inst;
        inst.mesh = &quad;
        inst.worldFromObject = Eigen::Translation3f(0, 0, zQuad);
        inst.material.baseColor = base;
        inst.material.specular = 0.0f;
        r.setMeshes({inst});
        const Image img = r.renderLinear(topCamera(), lights);
        const cv::Vec4f c = img.at<cv::Vec4f>(kH / 2, kW / 2);
        const float front = 2.0f - zQuad;  // gel between the slab's top and the quad
        const float t = std::exp(-sigma * front);
        for (int k = 0; k < 3; ++k)
            EXPECT_NEAR(c[k], base[k] * t, 0.01f) << "quad at z = " << zQuad << ", channel " << k;
        EXPECT_NEAR(c[3], 1.0f, 1e-6f);
    }
    // With scattering under ambient light the gel in front adds albedo * ambient * (1 - T).
    tf.absorption = Eigen::Vector3f::Constant(0.2f);
    tf.scattering = Eigen::Vector3f::Constant(0.4f);
    r.setTransferFunction(tf);
    MeshInstance inst;
    inst.mesh = &quad;
    inst.worldFromObject = Eigen::Translation3f(0, 0, 0.0f);
    inst.material.baseColor = base;
    r.setMeshes({inst});
    const Image img = r.renderLinear(topCamera(), lights);
    const cv::Vec4f c = img.at<cv::Vec4f>(kH / 2, kW / 2);
    const float t = std::exp(-0.6f * 2.0f), albedo = 0.4f / 0.6f;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], albedo * (1 - t) + base[k] * t, 0.01f);
}

}  // namespace
}  // namespace vitreo::render
