// The shadow of an instrument's tip against exact geometry, over tip heights 0.25 to 5 mm: the
// light pipe's disc lamp 9 mm above a flat retina, aimed at the tip's foot; a capped shaft of
// 0.9 mm lying along x with its tip at height h. Along the middle of the shaft's shadow, across
// the shadow of its tip, the lamp's visibility is computed here by quadrature over the
// disc (each point's segment to the receiver tested against the cylinder and its caps), and read
// from the renderer as the ratio of the image with shadows to the image without. Each height
// has its own camera straight down, pixels of at most 20 um (the default microscope view's
// scale) and fine enough for the penumbra to span 8 of them. Compared: the 50 % edge with the
// geometric shadow (within 0.5 px) and the 10-90 % width with the disc's (within 10 %).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
// Named: the suite is compiled as one unit, and other files have their own kLamp.
namespace tip_shadow {

constexpr double kPi = std::numbers::pi;
constexpr int kImageW = 24, kImageH = 256;
constexpr double kShaftRadius = 0.45, kShaftLength = 20, kLampRadius = 0.25;
const Eigen::Vector3d kLamp(3.0, 1.5, 9.0);
constexpr double kMaxPixelMm = 0.02, kCameraHeight = 30;

// Whether the segment p -> q meets the shaft: the cylinder of kShaftRadius about the axis from
// `tip` along +x for kShaftLength, with its two caps.
bool segmentHitsShaft(const Eigen::Vector3d& tip, const Eigen::Vector3d& p,
                      const Eigen::Vector3d& q) {
    const Eigen::Vector3d a = p - tip, d = q - p;
    const double r2 = kShaftRadius * kShaftRadius;
    // The side: (a.y + t d.y)^2 + (a.z + t d.z)^2 = r^2.
    const double A = d.y() * d.y() + d.z() * d.z(), B = 2 * (a.y() * d.y() + a.z() * d.z()),
                 C = a.y() * a.y() + a.z() * a.z() - r2;
    const double disc = B * B - 4 * A * C;
    if (A > 0 && disc >= 0)
        for (const double t :
             {(-B - std::sqrt(disc)) / (2 * A), (-B + std::sqrt(disc)) / (2 * A)}) {
            const double x = a.x() + t * d.x();
            if (t > 0 && t < 1 && x >= 0 && x <= kShaftLength) return true;
        }
    for (const double cap : {0.0, kShaftLength}) {
        if (d.x() == 0) continue;
        const double t = (cap - a.x()) / d.x();
        const double y = a.y() + t * d.y(), z = a.z() + t * d.z();
        if (t > 0 && t < 1 && y * y + z * z <= r2) return true;
    }
    return false;
}

// The lamp's visibility at receiver point p: the share of the disc's light (Lambertian, facing
// along its axis; each point weighted by both cosines over the squared distance) that reaches p.
double visibility(const Eigen::Vector3d& tip, const Eigen::Vector3d& lampAxis,
                  const Eigen::Vector3d& p) {
    const Eigen::Vector3d e1 = lampAxis.unitOrthogonal(), e2 = lampAxis.cross(e1);
    constexpr int kRings = 40, kSpokes = 80;
    double lit = 0, all = 0;
    for (int k = 0; k < kRings; ++k)
        for (int j = 0; j < kSpokes; ++j) {
            const double rho = kLampRadius * std::sqrt((k + 0.5) / kRings);
            const double phi = 2 * kPi * (j + 0.5 * (k % 2)) / kSpokes;
            const Eigen::Vector3d s = kLamp + rho * (std::cos(phi) * e1 + std::sin(phi) * e2);
            const Eigen::Vector3d toP = p - s;
            const double d2 = toP.squaredNorm();
            const double w = std::max(0.0, lampAxis.dot(toP)) * std::max(0.0, -toP.z()) / (d2 * d2);
            all += w;
            if (!segmentHitsShaft(tip, p, s)) lit += w;
        }
    return lit / all;
}

// Where f (increasing through `level` on [lo, hi]) crosses it, by bisection.
template <class F>
double crossing(F&& f, double level, double lo, double hi) {
    for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) < level ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

// The crossing of `level` in the sampled profile (s ascending) nearest to `near`: between the
// last sample below the level and the next above it, interpolated linearly; where samples sit
// on the level itself (the soft shadow's 32 taps make steps of 1/32), the middle of that run.
double sampledCrossing(const std::vector<std::pair<double, double>>& profile, double level,
                       double near) {
    double best = 1e30;
    for (std::size_t i = 0; i + 1 < profile.size(); ++i) {
        if (profile[i].second >= level) continue;
        std::size_t j = i + 1;
        while (j < profile.size() && profile[j].second == level) ++j;
        if (j == profile.size() || profile[j].second < level) continue;
        const auto [s0, v0] = profile[i];
        double s;
        if (j > i + 1) {
            s = 0.5 * (profile[i + 1].first + profile[j - 1].first);
        } else {
            const auto [s1, v1] = profile[j];
            s = s0 + (level - v0) / (v1 - v0) * (s1 - s0);
        }
        if (std::abs(s - near) < std::abs(best - near)) best = s;
    }
    return best;
}

TEST(ShadowPenumbra, TipShadowEdgeAndPenumbraMatchGeometryFromQuarterToFiveMillimetres) {
    Mesh plane = makeQuad(80.0f);
    Mesh shaft = makeCylinder(float(kShaftRadius), float(kShaftLength), 64);
    const Eigen::Vector3d lampAxis = (-kLamp).normalized();  // aimed at the tip's foot
    for (const double h : {0.25, 0.5, 1.0, 2.0, 3.5, 5.0}) {
        const Eigen::Vector3d tip(0, 0, h + kShaftRadius);  // the axis's end; bottom at h
        // The shaft's shadow runs along x through the shadow of the tip's centre: the line
        // along it, s > 0 beyond the tip (lit), s < 0 down the shadow's middle.
        const Eigen::Vector3d shadowOfTip =
            kLamp + (tip - kLamp) * (kLamp.z() / (kLamp.z() - tip.z()));
        const Eigen::Vector3d u(-1, 0, 0);
        auto along = [&](double s) { return visibility(tip, lampAxis, shadowOfTip + s * u); };
        const double x50 = crossing(along, 0.5, -4, 4), x10 = crossing(along, 0.1, -4, x50),
                     x90 = crossing(along, 0.9, x50, 4);
        const double width = x90 - x10;
        // The edge of the shadow the lamp's centre casts.
        const double xCentre = crossing(
            [&](double s) { return segmentHitsShaft(tip, shadowOfTip + s * u, kLamp) ? 0.0 : 1.0; },
            0.5, -4, 4);
        // The camera over the exact 50 % point, looking down, +y of the image along u.
        double pixel = std::min(kMaxPixelMm, width / 8);
        pixel = std::max(pixel, 2 * (1.5 * width + 10 * pixel) / kImageH);
        const double tanHalf = 0.5 * pixel * kImageH / kCameraHeight;
        const Eigen::Vector3d centre = shadowOfTip + x50 * u;
        const Camera camera = Camera::lookAt(
            (centre + Eigen::Vector3d(0, 0, kCameraHeight)).cast<float>(), centre.cast<float>(),
            u.cast<float>(), float(2 * std::atan(tanHalf) * 180 / kPi));

        RenderSettings rs;
        rs.width = kImageW;
        rs.height = kImageH;
        rs.shadowMapSize = 2048;
        Renderer r(test::sharedContext(), rs);
        Lights lights;
        SpotLight lamp;
        lamp.position = kLamp.cast<float>();
        lamp.direction = lampAxis.cast<float>();
        lamp.exponent = 11.5f;
        lamp.intensity = 100.0f;
        lamp.sourceRadiusMm = float(kLampRadius);
        lights.spots.push_back(lamp);
        Image shadowed, unshadowed;
        for (const bool casts : {true, false}) {
            MeshInstance ground, rod;
            ground.mesh = &plane;
            ground.material.baseColor = Eigen::Vector3f::Constant(0.5f);
            ground.material.specular = 0;
            ground.material.castsShadow = false;
            rod.mesh = &shaft;
            // makeCylinder runs along +z from its base: turned to run along +x from the tip.
            rod.worldFromObject = Eigen::Translation3f(tip.cast<float>()) *
                                  Eigen::AngleAxisf(float(kPi / 2), Eigen::Vector3f::UnitY());
            rod.material.castsShadow = casts;
            r.setMeshes({ground, rod});
            (casts ? shadowed : unshadowed) = r.renderLinear(camera, lights);
        }
        // The rendered visibility down the middle columns; row y sees s = ny tan(half) height.
        std::vector<std::pair<double, double>> profile;
        for (int y = kImageH - 1; y >= 0; --y) {
            double a = 0, b = 0;
            for (int x = kImageW / 2 - 1; x <= kImageW / 2; ++x) {
                a += shadowed.at<cv::Vec4f>(y, x)[1];
                b += unshadowed.at<cv::Vec4f>(y, x)[1];
            }
            const double ny = 1 - (y + 0.5) / kImageH * 2;
            profile.emplace_back(ny * tanHalf * kCameraHeight, a / b);
        }
        const double r50 = sampledCrossing(profile, 0.5, 0);
        const double rWidth =
            sampledCrossing(profile, 0.9, x90 - x50) - sampledCrossing(profile, 0.1, x10 - x50);
        std::cout << "tip height " << h << " mm: pixel " << pixel * 1000 << " um, 50 % edge "
                  << r50 / pixel << " px from the disc's (the centre's shadow "
                  << (xCentre - x50) / pixel << " px), penumbra " << rWidth / pixel << " px (exact "
                  << width / pixel << ")\n";
        // The edge: the rendered 50 % point against the geometric shadow, the one the lamp's
        // centre casts (the shadow map's silhouette). The disc's own 50 % point differs from it
        // where the silhouette is curved (the tip's end): by 1.6 px at 5 mm, a twentieth of the
        // penumbra's width, which the width's tolerance covers.
        EXPECT_NEAR(r50 / pixel, (xCentre - x50) / pixel, 0.5) << "tip height " << h;
        EXPECT_NEAR(rWidth / width, 1.0, 0.10) << "tip height " << h;
    }
}

}  // namespace tip_shadow
}  // namespace vitreo::render
