#include "tools/studies/PixelProjector.h"

#include <Eigen/Geometry>
#include <cmath>

#include "tools/studies/impl/Numbers.h"

namespace vitreo {

using shadow_impl::kNaN;

PixelProjector::PixelProjector(const render::Camera& camera, int width, int height)
    : mWidth(width), mHeight(height) {
    mClipFromWorld = camera.clipFromWorld(float(width) / float(height)).cast<double>();
    mWorldFromClip = mClipFromWorld.inverse();
}

std::optional<Eigen::Vector2d> PixelProjector::project(const Eigen::Vector3d& world) const {
    const Eigen::Vector4d c = mClipFromWorld * world.homogeneous();
    if (c.w() <= 0) return std::nullopt;
    const double x = c.x() / c.w(), y = c.y() / c.w();
    return Eigen::Vector2d((x + 1) * 0.5 * mWidth, (1 - y) * 0.5 * mHeight);
}

std::optional<Eigen::Vector3d> PixelProjector::retinaPoint(const Eigen::Vector2d& px,
                                                           double radiusMm) const {
    const double x = 2 * px.x() / mWidth - 1, y = 1 - 2 * px.y() / mHeight;
    const Eigen::Vector4d n = mWorldFromClip * Eigen::Vector4d(x, y, -1, 1);
    const Eigen::Vector4d f = mWorldFromClip * Eigen::Vector4d(x, y, 1, 1);
    const Eigen::Vector3d o = n.head<3>() / n.w();
    const Eigen::Vector3d d = (f.head<3>() / f.w() - o).normalized();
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
