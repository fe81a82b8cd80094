// The renderer's radiometry against closed forms, in linear radiance with no factor taken out:
// a spot lamp's profile (cos^n and the cone), its 1/(d^2 + R^2) falloff and the Lambertian
// 1/pi on a plane; the integrating sphere's interreflection (on its own, and as the plane
// receives it); and single scattering in a homogeneous slab lit from below by a directional
// light through the normalised Henyey-Greenstein phase function.
#include <cmath>
#include <numbers>

#include "render/Interreflection.h"
#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kImageW = 96, kImageH = 72;

// World point of the z = 0 plane seen through pixel centre (x, y) of a camera at `eye` looking
// down -z with +y up and a vertical field of view `fovDeg` (rows from the top).
Eigen::Vector3d planePoint(const Eigen::Vector3d& eye, double fovDeg, int x, int y) {
    const double t = std::tan(0.5 * fovDeg * kPi / 180.0);
    const double nx = ((x + 0.5) / kImageW * 2 - 1) * t * double(kImageW) / kImageH;
    const double ny = (1 - (y + 0.5) / kImageH * 2) * t;
    const Eigen::Vector3d d = Eigen::Vector3d(nx, ny, -1).normalized();
    return eye + d * (eye.z() / -d.z());
}

// The lamp straight above the plane's centre, aimed down; the plane a Lambertian quad.
struct LampOverPlane {
    static constexpr double kHeight = 10, kIntensity = 10, kAlbedo = 0.5, kRadius = 0.5;
    Mesh quad = makeQuad(60.0f);

    Image render(const SpotLight& lamp) {
        RenderSettings rs;
        rs.width = kImageW;
        rs.height = kImageH;
        Renderer r(test::sharedContext(), rs);
        MeshInstance plane;
        plane.mesh = &quad;
        plane.material.baseColor = Eigen::Vector3f::Constant(float(kAlbedo));
        plane.material.specular = 0.0f;
        plane.material.castsShadow = false;
        r.setMeshes({plane});
        Lights lights;
        lights.spots.push_back(lamp);
        return r.renderLinear(camera(), lights);
    }
    static Camera camera() { return Camera::lookAt({0, 0, 50}, {0, 0, 0}, {0, 1, 0}, 40.0f); }

    static SpotLight lamp() {
        SpotLight l;
        l.position = {0, 0, float(kHeight)};
        l.direction = {0, 0, -1};
        l.intensity = float(kIntensity);
        l.sourceRadiusMm = float(kRadius);
        l.castsShadows = false;
        return l;
    }

    // Largest relative error over the pixels where the expected radiance exceeds `floor`.
    template <class Profile>
    static double worstError(const Image& img, Profile&& profile, double floor, int& checked) {
        double worst = 0;
        checked = 0;
        for (int y = 0; y < kImageH; y += 3)
            for (int x = 0; x < kImageW; x += 3) {
                const Eigen::Vector3d p = planePoint({0, 0, 50}, 40.0, x, y);
                const double d2 = p.x() * p.x() + p.y() * p.y() + kHeight * kHeight;
                const double cosTheta = kHeight / std::sqrt(d2);
                // L = (albedo / pi) E cos(incidence), E = I(theta) / (d^2 + R^2).
                const double expected = kAlbedo / kPi * kIntensity * profile(cosTheta) * cosTheta /
                                        (d2 + kRadius * kRadius);
                if (expected < floor) continue;
                const double got = img.at<cv::Vec4f>(y, x)[1];
                worst = std::max(worst, std::abs(got - expected) / expected);
                ++checked;
            }
        return worst;
    }
};

TEST(Radiometry, CosineLobeLampOnALambertianPlane) {
    LampOverPlane scene;
    SpotLight l = LampOverPlane::lamp();
    l.profile = SpotProfile::CosineLobe;
    l.exponent = 3.0f;
    const Image img = scene.render(l);
    int checked = 0;
    const double worst = LampOverPlane::worstError(
        img, [](double c) { return std::pow(c, 3.0); }, 1e-4, checked);
    EXPECT_GT(checked, 300);
    // Float arithmetic in the shader and a vertex-interpolated position: well under 1 %.
    EXPECT_LT(worst, 0.01) << checked << " pixels";
}

TEST(Radiometry, ConeLampFallsLinearlyInTheAngle) {
    LampOverPlane scene;
    SpotLight l = LampOverPlane::lamp();
    l.profile = SpotProfile::Cone;
    l.coneAngleDeg = 60.0f;
    l.falloff = 0.5f;
    const Image img = scene.render(l);
    const double outer = 30.0 * kPi / 180.0, inner = 15.0 * kPi / 180.0;
    int checked = 0;
    const double worst = LampOverPlane::worstError(
        img,
        [&](double c) { return std::clamp((outer - std::acos(c)) / (outer - inner), 0.0, 1.0); },
        1e-3, checked);
    EXPECT_GT(checked, 30);
    EXPECT_LT(worst, 0.01) << checked << " pixels";
}

TEST(Radiometry, SingleScatteringInASlabFollowsTheHenyeyGreensteinPhase) {
    // 16 x 16 x 4 mm of density 1, lit from below at 30 degrees from the vertical, seen from
    // above along -z: at depth s the light has come (Z - s) / cos(a) through the slab and the
    // camera looks through s, so L = sigma_s E p(cos a) (e^{-b Z} - e^{-a' Z}) / (a' - b) with
    // a' = sigma_t / cos(a), b = sigma_t, and the light's travel and the view at cos(theta) =
    // cos(a).
    const float voxel = 0.25f;
    const VolumeData slab = test::centredVolume({64, 64, 16}, voxel, 1.0f);
    const double sigmaS = 0.2, sigmaA = 0.05, sigmaT = sigmaS + sigmaA, z = 16 * voxel;
    const double alpha = 30.0 * kPi / 180.0;
    for (const double g : {0.0, 0.6, -0.3}) {
        RenderSettings rs;
        rs.width = kImageW;
        rs.height = kImageH;
        rs.stepVoxels = 0.25f;
        rs.shadowStepVoxels = 0.25f;
        Renderer r(test::sharedContext(), rs);
        r.setVolume(&slab);
        TransferFunction tf;
        tf.absorption = Eigen::Vector3f::Constant(float(sigmaA));
        tf.scattering = Eigen::Vector3f::Constant(float(sigmaS));
        tf.anisotropy = float(g);
        tf.densityCutoff = 1e-4f;
        r.setTransferFunction(tf);
        Lights lights;
        DirectionalLight sun;
        sun.directionToLight = {float(std::sin(alpha)), 0.0f, float(-std::cos(alpha))};
        sun.colour = Eigen::Vector3f::Ones();
        sun.intensity = 1.0f;
        sun.castsShadows = false;
        lights.directionals.push_back(sun);
        const Image img =
            r.renderLinear(Camera::lookAt({0, 0, 30}, {0, 0, 0}, {0, 1, 0}, 4.0f), lights);
        const double c = std::cos(alpha);
        const double phase = (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * c, 1.5));
        const double a = sigmaT / c, b = sigmaT;
        const double expected = sigmaS * phase * (std::exp(-b * z) - std::exp(-a * z)) / (a - b);
        double sum = 0;
        for (int y = kImageH / 2 - 2; y < kImageH / 2 + 2; ++y)
            for (int x = kImageW / 2 - 2; x < kImageW / 2 + 2; ++x)
                sum += img.at<cv::Vec4f>(y, x)[1];
        const double got = sum / 16;
        // The light volume's transmittance is marched and interpolated on its coarser grid,
        // the view ray in quarter-voxel steps: within 2 %.
        EXPECT_NEAR(got / expected, 1.0, 0.02) << "g = " << g << ": " << got << " vs " << expected;
    }
}

// A lamp of exponent 0 at the centre of a sphere of radius R lights its lower half with
// E0 = I / (R^2 + a^2) at normal incidence. With the albedo rho on the whole wall, <rho E0> =
// rho E0 / 2 and E = <rho E0> / (1 - rho); with the upper half open, <rho> = rho / 2.
TEST(Radiometry, IntegratingSphereInterreflection) {
    constexpr float kR = 12.0f, kI = 50.0f, kA = 0.3f, kRho = 0.5f;
    SpotLight lamp;
    lamp.position = Eigen::Vector3f::Zero();
    lamp.direction = {0, 0, -1};
    lamp.exponent = 0.0f;
    lamp.intensity = kI;
    lamp.sourceRadiusMm = kA;
    const double e0 = kI / (kR * kR + kA * kA);
    for (const bool open : {false, true}) {
        const SphericalEnclosure wall =
            makeSphericalEnclosure({0, 0, 0}, kR, 4096, [&](const Eigen::Vector3f& d) {
                return Eigen::Vector3f::Constant(open && d.z() > 0 ? 0.0f : kRho);
            });
        const double meanRho = open ? kRho / 2 : kRho;
        const double expected = kRho * e0 / 2 / (1 - meanRho);
        const Eigen::Vector3f got = interreflectedIrradiance(wall, {lamp}, {});
        // The Fibonacci patches split the hemispheres within a patch: 1e-3.
        EXPECT_NEAR(got.y() / expected, 1.0, 1e-3) << (open ? "half open" : "closed");
        EXPECT_FLOAT_EQ(got.x(), got.z());
    }
    // A wide square 1 mm under the lamp shadows the wall below it: only the band -1 < z < 0,
    // 1 / (2 R) of the sphere's area, keeps its direct light.
    Mesh cap = makeQuad(200.0f);
    MeshInstance blocker;
    blocker.mesh = &cap;
    blocker.worldFromObject = Eigen::Translation3f(0, 0, -1) * Eigen::Affine3f::Identity();
    const SphericalEnclosure closed = makeSphericalEnclosure(
        {0, 0, 0}, kR, 1024,
        [&](const Eigen::Vector3f&) { return Eigen::Vector3f::Constant(kRho); });
    const double band = kRho * e0 / (2 * kR) / (1 - kRho);
    EXPECT_NEAR(interreflectedIrradiance(closed, {lamp}, {blocker}).y() / band, 1.0, 0.05);
}

// The plane receives the interreflected irradiance E from every direction alike: L = rho E / pi.
TEST(Radiometry, InterreflectedLightOnALambertianPlane) {
    LampOverPlane scene;
    RenderSettings rs;
    rs.width = kImageW;
    rs.height = kImageH;
    Renderer r(test::sharedContext(), rs);
    MeshInstance plane;
    plane.mesh = &scene.quad;
    plane.material.baseColor = Eigen::Vector3f::Constant(float(LampOverPlane::kAlbedo));
    plane.material.specular = 0.0f;
    r.setMeshes({plane});
    Lights lights;
    lights.interreflection = Eigen::Vector3f::Constant(2.0f);
    const Image img = r.renderLinear(LampOverPlane::camera(), lights);
    EXPECT_NEAR(img.at<cv::Vec4f>(kImageH / 2, kImageW / 2)[1], LampOverPlane::kAlbedo * 2 / kPi,
                1e-5);
}

}  // namespace
}  // namespace vitreo::render
