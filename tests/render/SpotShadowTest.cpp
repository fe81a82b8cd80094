// The lamp's shadow of a sphere on a plane, against the shadow geometry predicts: a pixel's
// plane point P is in shadow when the segment from P to the lamp meets the sphere.
#include <cmath>
#include <optional>

#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

constexpr int kSpotW = 160, kSpotH = 120;
const Eigen::Vector3f kLamp(-15.0f, 0.0f, 20.0f);
const Eigen::Vector3f kAim(2.0f, 0.0f, 0.0f);
const float kSphereRadius = 2.0f;

Camera camera() {
    return Camera::lookAt({0, 0, 40}, {0, 0, 0}, {0, 1, 0}, 36.0f);
}

SpotLight lamp(float sourceRadius) {
    SpotLight l;
    l.position = kLamp;
    l.direction = kAim - kLamp;
    l.profile = SpotProfile::Cone;  // a hard-edged cone: the plane is unlit outside it
    l.coneAngleDeg = 60.0f;
    l.falloff = 0.1f;
    l.intensity = 400.0f;
    l.sourceRadiusMm = sourceRadius;
    return l;
}

// Distance along the ray o + t d (d unit) to a sphere, if hit.
std::optional<float> hitSphere(const Eigen::Vector3f& o, const Eigen::Vector3f& d,
                               const Eigen::Vector3f& c, float r) {
    const Eigen::Vector3f oc = o - c;
    const float b = oc.dot(d), q = oc.squaredNorm() - r * r, disc = b * b - q;
    if (disc < 0) return std::nullopt;
    const float t = -b - std::sqrt(disc);
    if (t <= 0) return std::nullopt;
    return t;
}

struct Scene {
    Mesh plane = makeQuad(60.0f);
    Mesh sphere = makeSphere(kSphereRadius, 96, 48);
};

// Luminance of the plane lit by the lamp, with or without the sphere casting its shadow.
cv::Mat renderPlane(Renderer& r, const Scene& s, const Eigen::Vector3f& centre, bool withSphere,
                    float sourceRadius) {
    std::vector<MeshInstance> meshes;
    MeshInstance plane;
    plane.mesh = &s.plane;
    plane.material.baseColor = {0.8f, 0.8f, 0.8f};
    plane.material.specular = 0.0f;
    plane.material.castsShadow = false;
    meshes.push_back(plane);
    MeshInstance ball;
    ball.mesh = &s.sphere;
    ball.worldFromObject = Eigen::Translation3f(centre);
    ball.material.castsShadow = withSphere;
    meshes.push_back(ball);
    r.setMeshes(meshes);
    Lights lights;
    lights.spots.push_back(lamp(sourceRadius));
    const Image img = r.renderLinear(camera(), lights);
    cv::Mat lum(kSpotH, kSpotW, CV_32F);
    for (int y = 0; y < kSpotH; ++y)
        for (int x = 0; x < kSpotW; ++x) {
            const cv::Vec4f c = img.at<cv::Vec4f>(y, x);
            lum.at<float>(y, x) = (c[0] + c[1] + c[2]) / 3.0f;
        }
    return lum;
}

// Per pixel (top-down rows): the plane point the camera sees, or nothing where the sphere is
// in front (those pixels are left out of both the rendered and the predicted shadow).
std::vector<std::optional<Eigen::Vector3f>> planePoints(const Eigen::Vector3f& centre) {
    const Camera cam = camera();
    const Eigen::Matrix4f worldFromClip = cam.clipFromWorld(float(kSpotW) / kSpotH).inverse();
    std::vector<std::optional<Eigen::Vector3f>> out(kSpotW * kSpotH);
    for (int y = 0; y < kSpotH; ++y)
        for (int x = 0; x < kSpotW; ++x) {
            const Eigen::Vector4f clip(2.0f * (x + 0.5f) / kSpotW - 1.0f,
                                       1.0f - 2.0f * (y + 0.5f) / kSpotH, 1.0f, 1.0f);
            const Eigen::Vector4f w = worldFromClip * clip;
            const Eigen::Vector3f d = (w.head<3>() / w.w() - cam.eye).normalized();
            if (hitSphere(cam.eye, d, centre, kSphereRadius)) continue;
            const float t = -cam.eye.z() / d.z();
            out[y * kSpotW + x] = cam.eye + t * d;
        }
    return out;
}

struct Blob {
    double area = 0, cx = 0, cy = 0;
    double radius() const { return std::sqrt(area / M_PI); }
};

Blob blob(const std::vector<bool>& mask) {
    Blob b;
    for (int y = 0; y < kSpotH; ++y)
        for (int x = 0; x < kSpotW; ++x)
            if (mask[y * kSpotW + x]) {
                b.area += 1;
                b.cx += x;
                b.cy += y;
            }
    if (b.area > 0) {
        b.cx /= b.area;
        b.cy /= b.area;
    }
    return b;
}

class SpotShadow : public ::testing::Test {
protected:
    void SetUp() override {
        RenderSettings rs;
        rs.width = kSpotW;
        rs.height = kSpotH;
        rs.shadowMapSize = 2048;
        renderer = std::make_unique<Renderer>(test::sharedContext(), rs);
    }
    std::unique_ptr<Renderer> renderer;
    Scene scene;
};

TEST_F(SpotShadow, CentroidAndRadiusMatchGeometry) {
    const Eigen::Vector3f centre(-5.0f, 1.0f, 8.0f);
    const cv::Mat lit = renderPlane(*renderer, scene, centre, false, 0.0f);
    const cv::Mat shadowed = renderPlane(*renderer, scene, centre, true, 0.0f);
    const auto points = planePoints(centre);
    std::vector<bool> rendered(kSpotW * kSpotH, false), predicted(kSpotW * kSpotH, false);
    for (int y = 0; y < kSpotH; ++y)
        for (int x = 0; x < kSpotW; ++x) {
            const auto& p = points[y * kSpotW + x];
            if (!p || lit.at<float>(y, x) <= 1e-4f) continue;
            rendered[y * kSpotW + x] = shadowed.at<float>(y, x) < 0.5f * lit.at<float>(y, x);
            const Eigen::Vector3f toLamp = kLamp - *p;
            const auto t = hitSphere(*p, toLamp.normalized(), centre, kSphereRadius);
            predicted[y * kSpotW + x] = t && *t < toLamp.norm();
        }
    const Blob br = blob(rendered), bp = blob(predicted);
    ASSERT_GT(bp.area, 50) << "the predicted shadow should be well inside the image";
    EXPECT_NEAR(br.cx, bp.cx, 1.0);
    EXPECT_NEAR(br.cy, bp.cy, 1.0);
    EXPECT_NEAR(br.radius(), bp.radius(), 1.0);
}

TEST_F(SpotShadow, PlaneIsUnlitOutsideTheCone) {
    const Eigen::Vector3f centre(-5.0f, 1.0f, 8.0f);
    const cv::Mat lit = renderPlane(*renderer, scene, centre, true, 0.0f);
    const auto points = planePoints(centre);
    const SpotLight l = lamp(0.0f);
    const Eigen::Vector3f axis = l.direction.normalized();
    const float halfAngle = 0.5f * l.coneAngleDeg * float(M_PI) / 180.0f;
    int outside = 0, inside = 0;
    for (int y = 0; y < kSpotH; ++y)
        for (int x = 0; x < kSpotW; ++x) {
            const auto& p = points[y * kSpotW + x];
            if (!p) continue;
            const float angle =
                std::acos(std::clamp((*p - kLamp).normalized().dot(axis), -1.f, 1.f));
            if (angle > halfAngle * 1.02f) {
                ++outside;
                EXPECT_EQ(lit.at<float>(y, x), 0.0f) << "pixel " << x << "," << y;
            } else if (angle < 0.8f * halfAngle) {
                ++inside;
            }
        }
    EXPECT_GT(outside, 100);
    EXPECT_GT(inside, 100);
}

// Width (pixels) of the 10%-90% visibility ramp on the shadow's far edge, along +x through
// the shadow's centre row.
double penumbraWidth(const cv::Mat& lit, const cv::Mat& shadowed) {
    std::vector<bool> mask(kSpotW * kSpotH, false);
    for (int y = 0; y < kSpotH; ++y)
        for (int x = 0; x < kSpotW; ++x)
            mask[y * kSpotW + x] = lit.at<float>(y, x) > 1e-4f &&
                                   shadowed.at<float>(y, x) < 0.5f * lit.at<float>(y, x);
    const Blob b = blob(mask);
    const int row = static_cast<int>(std::lround(b.cy));
    int x10 = -1, x90 = -1;
    for (int x = static_cast<int>(b.cx); x < kSpotW; ++x) {
        const float v = shadowed.at<float>(row, x) / std::max(lit.at<float>(row, x), 1e-6f);
        if (x10 < 0 && v > 0.1f) x10 = x;
        if (x90 < 0 && v > 0.9f) {
            x90 = x;
            break;
        }
    }
    EXPECT_GE(x10, 0);
    EXPECT_GE(x90, 0);
    return x90 - x10;
}

TEST_F(SpotShadow, PenumbraWidensAsTheOccluderMovesAwayFromThePlane) {
    const float sourceRadius = 1.0f;
    // Same line from the lamp, so the shadow stays in place; h: height above the plane.
    const Eigen::Vector3f towards = (Eigen::Vector3f(1.0f, 1.0f, 0.0f) - kLamp).normalized();
    const Eigen::Vector3f low = kLamp + towards * ((kLamp.z() - 3.0f) / -towards.z());
    const Eigen::Vector3f high = kLamp + towards * ((kLamp.z() - 10.0f) / -towards.z());
    const double wLow = penumbraWidth(renderPlane(*renderer, scene, low, false, sourceRadius),
                                      renderPlane(*renderer, scene, low, true, sourceRadius));
    const double wHigh = penumbraWidth(renderPlane(*renderer, scene, high, false, sourceRadius),
                                       renderPlane(*renderer, scene, high, true, sourceRadius));
    // Geometry: w ~ 2 R (dReceiver - dBlocker) / dBlocker grows about 4x from h = 3 to 10.
    EXPECT_GT(wHigh, 1.5 * wLow) << "low " << wLow << " px, high " << wHigh << " px";
    EXPECT_GE(wLow, 1.0);
}

}  // namespace
}  // namespace vitreo::render
