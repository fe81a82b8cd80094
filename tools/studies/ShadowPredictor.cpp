#include "tools/studies/ShadowPredictor.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "tools/scene/EyeModel.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/studies/impl/Numbers.h"
#include "tools/studies/impl/Polygon.h"
#include "tools/studies/impl/ShadowEdge.h"

namespace vitreo {

using namespace shadow_impl;

namespace {

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& n) {
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    return n.cross(helper).normalized();
}

// How far up the shaft (mm from the apex) the tip region reaches: to where its shadow lies 3 mm
// from the apex's, enough for the tip region and the penumbra's cross-section; beyond, rays
// from the lamp turn flat.
double tipRegionMm(const Eigen::Vector3d& lamp, const Eigen::Vector3d& apex,
                   const Eigen::Vector3d& axis, double radiusMm) {
    const auto apexShadow = rayExitSphere(lamp, apex, radiusMm);
    double clipMm = 0.5;
    while (clipMm < 4.0) {
        const auto s = rayExitSphere(lamp, apex + clipMm * axis, radiusMm);
        if (!s || !apexShadow || (*s - *apexShadow).norm() > 3.0) break;
        clipMm += 0.1;
    }
    return clipMm;
}

// The world points of the mesh below object z = zClip, and where its edges cross that plane:
// the tip region, convex as the shaft is.
std::vector<Eigen::Vector3d> clippedBody(const render::Mesh& mesh,
                                         const Eigen::Affine3d& worldFromObject, double zClip) {
    std::vector<Eigen::Vector3d> body;
    for (const Eigen::Vector3f& p : mesh.positions)
        if (p.z() <= zClip) body.push_back(worldFromObject * p.cast<double>());
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const Eigen::Vector3d a = mesh.positions[mesh.indices[t + e]].cast<double>();
            const Eigen::Vector3d b = mesh.positions[mesh.indices[t + (e + 1) % 3]].cast<double>();
            if ((a.z() - zClip) * (b.z() - zClip) >= 0) continue;
            const double s = (zClip - a.z()) / (b.z() - a.z());
            body.push_back(worldFromObject * (a + s * (b - a)));
        }
    return body;
}

// A square grid of kSub x kSub cells per pixel, `size` cells wide, from `origin` (px); cell
// (i, j) has its centre at origin + (i + 0.5, j + 0.5) / kSub.
struct SubpixelGrid {
    static constexpr int kSub = 4;
    static constexpr int kShift = 8;  // fractional bits of the polygon vertices
    Eigen::Vector2d origin;
    int size = 0;

    std::vector<cv::Point> vertices(const std::vector<cv::Point2f>& hull) const {
        std::vector<cv::Point> pts;
        for (const cv::Point2f& q : hull)
            pts.emplace_back(int(std::lround(((q.x - origin.x()) * kSub - 0.5) * (1 << kShift))),
                             int(std::lround(((q.y - origin.y()) * kSub - 0.5) * (1 << kShift))));
        return pts;
    }
    Eigen::Vector2d centre(int col, int row) const {
        return origin + Eigen::Vector2d(col + 0.5, row + 0.5) / kSub;
    }
};

// The cells where more than half of the lamp's samples are hidden, outside the silhouette.
cv::Mat halfShadowRegion(const SubpixelGrid& grid,
                         const std::vector<std::vector<cv::Point2f>>& shadows,
                         const std::vector<cv::Point2f>& silhouette) {
    const int size = grid.size;
    cv::Mat count(size, size, CV_16U, cv::Scalar(0)), one(size, size, CV_8U);
    for (const auto& hull : shadows) {
        if (hull.size() < 3) continue;
        one.setTo(0);
        cv::fillConvexPoly(one, grid.vertices(hull), cv::Scalar(1), cv::LINE_8,
                           SubpixelGrid::kShift);
        cv::add(count, one, count, cv::noArray(), CV_16U);
    }
    cv::Mat region = count > int(shadows.size()) / 2;  // more than half the lamp hidden
    cv::Mat sil(size, size, CV_8U, cv::Scalar(0));
    if (silhouette.size() >= 3)
        cv::fillConvexPoly(sil, grid.vertices(silhouette), cv::Scalar(255), cv::LINE_8,
                           SubpixelGrid::kShift);
    region.setTo(0, sil);
    return region;
}

// The closest pair between the silhouette (a) and the boundary cells of `region` (b).
PointPair closestToOutline(const SubpixelGrid& grid, const cv::Mat& region,
                           const std::vector<cv::Point2f>& silhouette) {
    const int size = grid.size;
    auto in = [&](int r, int c) { return region.at<uint8_t>(r, c) != 0; };
    PointPair best;
    for (int r = 0; r < size; ++r)
        for (int c = 0; c < size; ++c) {
            if (!in(r, c)) continue;
            const bool interior = r > 0 && c > 0 && r + 1 < size && c + 1 < size && in(r - 1, c) &&
                                  in(r + 1, c) && in(r, c - 1) && in(r, c + 1);
            if (interior) continue;
            const Eigen::Vector2d q = grid.centre(c, r);
            const Eigen::Vector2d a =
                insidePolygon(silhouette, q) ? q : closestOnOutline(silhouette, q);
            if ((q - a).norm() < best.distance) best = {a, q, (q - a).norm()};
        }
    return best;
}

}  // namespace

ShadowPredictor::ShadowPredictor(const StudySetup& setup, const Scene& scene,
                                 const render::Mesh& mesh, const PixelProjector& projector,
                                 int lampSamples)
    : mSetup(setup), mProjector(projector) {
    const std::vector<PoseKey> poses = posesAt(scene, 0.0);
    const InstrumentSpec& vit = scene.instruments[setup.vitrector];
    const PoseKey& tip = poses[setup.vitrector];
    const PoseKey& lamp = poses[setup.lightPipe];
    mApex = tip.tipMm;
    mAxis = -tip.direction.normalized();
    mLamp = lamp.tipMm;
    mSourceMm = scene.instruments[setup.lightPipe].lamp->sourceSizeMm;

    const double clipMm = tipRegionMm(mLamp, mApex, mAxis, setup.retinaRadiusMm);
    // Object z runs along the shaft, scaled by length / 30 (EyeModel.h).
    const Eigen::Affine3d worldFromObject = instrumentWorldFromObject(vit, tip).cast<double>();
    mBody = clippedBody(mesh, worldFromObject, clipMm / (vit.lengthMm / 30.0));

    std::vector<Eigen::Vector2d> silhouette;
    for (const Eigen::Vector3d& q : mBody)
        if (const auto px = projector.project(q)) silhouette.push_back(*px);
    mSilhouette = hullOf(silhouette);
    mHardShadow = shadowHull(mLamp);
    // Points of the lamp's disc (the fibre's end face, perpendicular to its axis), spread evenly
    // (Vogel's golden-angle disc).
    const Eigen::Vector3d u = anyPerpendicular(lamp.direction.normalized());
    const Eigen::Vector3d w = lamp.direction.normalized().cross(u);
    const int n = mSourceMm > 0 ? std::max(lampSamples, 1) : 1;
    for (int k = 0; k < n; ++k) {
        const double r = 0.5 * mSourceMm * std::sqrt((k + 0.5) / n);
        const double a = k * 2.399963229728653;
        mShadows.push_back(shadowHull(mLamp + r * (std::cos(a) * u + std::sin(a) * w)));
    }
}

std::vector<cv::Point2f> ShadowPredictor::shadowHull(const Eigen::Vector3d& from) const {
    std::vector<Eigen::Vector2d> pts;
    for (const Eigen::Vector3d& q : mBody)
        if (const auto s = rayExitSphere(from, q, mSetup.retinaRadiusMm))
            if (const auto px = mProjector.project(*s)) pts.push_back(*px);
    return hullOf(pts);
}

double ShadowPredictor::visibility(const Eigen::Vector2d& px) const {
    int hidden = 0;
    for (const auto& hull : mShadows) hidden += insidePolygon(hull, px) ? 1 : 0;
    return 1.0 - double(hidden) / double(mShadows.size());
}

bool ShadowPredictor::inSilhouette(const Eigen::Vector2d& px) const {
    return insidePolygon(mSilhouette, px);
}

ShadowPrediction ShadowPredictor::predict() const {
    ShadowPrediction p;
    const double R = mSetup.retinaRadiusMm;
    const auto apexShadow = rayExitSphere(mLamp, mApex, R);
    p.apexPx = mProjector.project(mApex).value_or(Eigen::Vector2d(kNaN, kNaN));
    p.apexShadowPx = apexShadow
                         ? mProjector.project(*apexShadow).value_or(Eigen::Vector2d(kNaN, kNaN))
                         : Eigen::Vector2d(kNaN, kNaN);
    p.pointGapPx = (p.apexShadowPx - p.apexPx).norm();
    p.pointGapMm = mProjector.retinaDistanceMm(p.apexPx, p.apexShadowPx, R);
    p.mmPerPx = mProjector.mmPerPx(p.apexPx, R);
    p.hardGapPx = polygonDistance(mSilhouette, mHardShadow).distance;
    softShadowGap(p);
    return p;
}

void ShadowPredictor::softShadowGap(ShadowPrediction& p) const {
    // The soft shadow's 50 % region on a 4x finer grid around the apex's shadow, outside the
    // silhouette; the gap is its closest approach to the silhouette.
    const double half = 2.5 / p.mmPerPx;
    const SubpixelGrid grid{p.apexShadowPx - Eigen::Vector2d(half, half),
                            int(std::ceil(2 * half * SubpixelGrid::kSub))};
    const cv::Mat region = halfShadowRegion(grid, mShadows, mSilhouette);
    const PointPair best = closestToOutline(grid, region, mSilhouette);
    if (!std::isfinite(best.distance)) {
        p.gapPx = p.gapMm = kNaN;
        return;
    }
    p.tipPx = best.a;
    p.shadowTipPx = best.b;
    // Region cells are centres inside the 50 % contour; the contour lies half a cell further.
    p.gapPx = std::max(0.0, best.distance - 0.5 / SubpixelGrid::kSub);
    const double pairPx = (best.b - best.a).norm();
    p.gapMm =
        pairPx > 1e-6
            ? p.gapPx * mProjector.retinaDistanceMm(best.a, best.b, mSetup.retinaRadiusMm) / pairPx
            : p.gapPx * p.mmPerPx;
}

double ShadowPredictor::penumbraPx(const Eigen::Vector2d& centre, const Eigen::Vector2d& outward,
                                   double halfLengthPx) const {
    // Sampled as the measurement samples a render: at pixel centres, interpolated bilinearly.
    std::map<std::pair<int, int>, double> atPixel;
    auto pixel = [&](int c, int r) {
        const auto key = std::make_pair(c, r);
        auto it = atPixel.find(key);
        if (it == atPixel.end()) {
            const Eigen::Vector2d q = pixelCentre(c, r);
            it = atPixel.emplace(key, inSilhouette(q) ? kNaN : visibility(q)).first;
        }
        return it->second;
    };
    std::vector<double> t, v;
    for (double s = -halfLengthPx; s <= halfLengthPx; s += 0.1) {
        const Eigen::Vector2d q = centre + s * outward;
        const double x = q.x() - 0.5, y = q.y() - 0.5;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        t.push_back(s);
        v.push_back((1 - fy) * ((1 - fx) * pixel(x0, y0) + fx * pixel(x0 + 1, y0)) +
                    fy * ((1 - fx) * pixel(x0, y0 + 1) + fx * pixel(x0 + 1, y0 + 1)));
    }
    return outerEdge(t, v).width;
}

double ShadowPredictor::penumbraFormulaPx(const Eigen::Vector2d& edgePx) const {
    // The tip-region point whose (point-lamp) shadow lands nearest the edge casts it.
    const double R = mSetup.retinaRadiusMm;
    double best = std::numeric_limits<double>::infinity(), ratio = kNaN;
    for (const Eigen::Vector3d& q : mBody) {
        const auto s = rayExitSphere(mLamp, q, R);
        if (!s) continue;
        const auto px = mProjector.project(*s);
        if (!px || (*px - edgePx).norm() >= best) continue;
        best = (*px - edgePx).norm();
        // h / (H - h) by similar triangles along the ray: (lamp-receiver - lamp-blocker) /
        // lamp-blocker.
        ratio = ((*s - mLamp).norm() - (q - mLamp).norm()) / (q - mLamp).norm();
    }
    return mSourceMm * ratio / mProjector.mmPerPx(edgePx, R);
}

}  // namespace vitreo
