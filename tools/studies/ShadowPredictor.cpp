#include "tools/studies/ShadowPredictor.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <utility>

#include "tools/scene/EyeModel.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/studies/ShadowMeasurement.h"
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
    silhouette.clear();
    for (const Eigen::Vector3f& q : mesh.positions)
        if (const auto px = projector.project(worldFromObject * q.cast<double>()))
            silhouette.push_back(*px);
    mWholeSilhouette = hullOf(silhouette);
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
    readPredictedCue(p);
    return p;
}

void ShadowPredictor::readPredictedCue(ShadowPrediction& p) const {
    // The two images readCue takes, drawn from geometry: the whole instrument's silhouette, and
    // the lamp's visibility within 3.5 mm of the apex's shadow (lit beyond, where the tip
    // region's shadow ends), both at pixel centres as a render samples them.
    const int w = mProjector.width(), h = mProjector.height();
    cv::Mat sil(h, w, CV_8U, cv::Scalar(0));
    cv::Mat vis(h, w, CV_32F, cv::Scalar(1.0f));
    const double half = 3.5 / p.mmPerPx;
    const int c0 = std::max(0, int(std::floor(p.apexShadowPx.x() - half)));
    const int c1 = std::min(w - 1, int(std::ceil(p.apexShadowPx.x() + half)));
    const int r0 = std::max(0, int(std::floor(p.apexShadowPx.y() - half)));
    const int r1 = std::min(h - 1, int(std::ceil(p.apexShadowPx.y() + half)));
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            const Eigen::Vector2d q = pixelCentre(c, r);
            if (insidePolygon(mWholeSilhouette, q)) {
                sil.at<uint8_t>(r, c) = 255;
                vis.at<float>(r, c) = float(kNaN);
            } else if (c >= c0 && c <= c1 && r >= r0 && r <= r1) {
                vis.at<float>(r, c) = float(visibility(q));
            }
        }
    const ShadowMeasurement cue = readCue(sil, vis,
                                          CueGeometry{mProjector, mSetup.retinaRadiusMm, p.apexPx,
                                                      mApex, &mSetup.scene.eye, p.apexShadowPx});
    if (cue.silhouettePixels == 0 || cue.shadowPixels == 0) {
        p.gapPx = p.gapMm = p.footToShadowMm = p.penumbraPx = kNaN;
        return;
    }
    p.tipPx = cue.tipPx;
    p.shadowTipPx = cue.shadowTipPx;
    p.tipEndPx = cue.tipEndPx;
    p.gapPx = cue.gapPx;
    p.gapMm = cue.gapMm;
    p.footToShadowMm = cue.footToShadowMm;
    p.penumbraPx = cue.ok ? cue.penumbraPx : kNaN;
    p.penumbraEdgePx = 0.5 * (cue.edge10 + cue.edge90);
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
