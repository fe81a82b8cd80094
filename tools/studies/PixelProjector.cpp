#include "tools/studies/PixelProjector.h"

#include <Eigen/Geometry>
#include <cmath>

#include "tools/studies/impl/Numbers.h"

namespace vitreo {

using shadow_impl::kNaN;

PixelProjector::PixelProjector(const render::Camera& camera, int width, int height,
                               std::optional<WideAngleLens> lens)
    : mLens(lens), mWidth(width), mHeight(height) {
    mClipFromWorld = camera.clipFromWorld(float(width) / float(height)).cast<double>();
    mWorldFromClip = mClipFromWorld.inverse();
    mWorldFromCamera = camera.worldFromCamera().cast<double>();
}

std::optional<Eigen::Vector2d> PixelProjector::project(const Eigen::Vector3d& world) const {
    if (mLens) return mLens->pixelOf(mWorldFromCamera.inverse() * world);
    const Eigen::Vector4d c = mClipFromWorld * world.homogeneous();
    if (c.w() <= 0) return std::nullopt;
    const double x = c.x() / c.w(), y = c.y() / c.w();
    return Eigen::Vector2d((x + 1) * 0.5 * mWidth, (1 - y) * 0.5 * mHeight);
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> PixelProjector::ray(
    const Eigen::Vector2d& px) const {
    if (mLens) {
        const auto d = mLens->directionOf(px);
        if (!d) return std::nullopt;
        return std::make_pair(mWorldFromCamera.translation(),
                              (mWorldFromCamera.linear() * *d).normalized());
    }
    const double x = 2 * px.x() / mWidth - 1, y = 1 - 2 * px.y() / mHeight;
    const Eigen::Vector4d n = mWorldFromClip * Eigen::Vector4d(x, y, -1, 1);
    const Eigen::Vector4d f = mWorldFromClip * Eigen::Vector4d(x, y, 1, 1);
    const Eigen::Vector3d o = n.head<3>() / n.w();
    return std::make_pair(o, Eigen::Vector3d((f.head<3>() / f.w() - o).normalized()));
}

std::optional<Eigen::Vector3d> PixelProjector::retinaPoint(const Eigen::Vector2d& px,
                                                           double radiusMm) const {
    const auto r = ray(px);
    if (!r) return std::nullopt;
    const auto& [o, d] = *r;
    const double b = o.dot(d), c = o.squaredNorm() - radiusMm * radiusMm;
    const double disc = b * b - c;
    if (disc < 0) return std::nullopt;
    return o + (-b + std::sqrt(disc)) * d;
}

double PixelProjector::retinaDistanceMm(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                        double radiusMm) const {
    const auto p = retinaPoint(a, radiusMm), q = retinaPoint(b, radiusMm);
    if (!p || !q) return kNaN;
    return radiusMm * std::atan2(p->cross(*q).norm(), p->dot(*q));
}

double PixelProjector::mmPerPx(const Eigen::Vector2d& px, double radiusMm) const {
    const double dx =
        retinaDistanceMm(px - Eigen::Vector2d(0.5, 0), px + Eigen::Vector2d(0.5, 0), radiusMm);
    const double dy =
        retinaDistanceMm(px - Eigen::Vector2d(0, 0.5), px + Eigen::Vector2d(0, 0.5), radiusMm);
    return 0.5 * (dx + dy);
}

std::optional<Eigen::Vector3d> rayExitSphere(const Eigen::Vector3d& from,
                                             const Eigen::Vector3d& through, double radiusMm) {
    const Eigen::Vector3d dv = through - from;
    if (dv.norm() < 1e-12) return std::nullopt;
    const Eigen::Vector3d d = dv.normalized();
    const double b = from.dot(d), c = from.squaredNorm() - radiusMm * radiusMm;
    if (c >= 0) return std::nullopt;
    return from + (-b + std::sqrt(b * b - c)) * d;
}

}  // namespace vitreo
