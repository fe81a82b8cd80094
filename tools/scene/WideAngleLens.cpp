#include "tools/scene/WideAngleLens.h"

#include <algorithm>
#include <cmath>

namespace vitreo {

double WideAngleLens::radiusPx() const {
    return 0.5 * std::min(width, height);
}

double WideAngleLens::halfFieldRad() const {
    return 0.5 * fovDeg * M_PI / 180.0;
}

std::optional<Eigen::Vector2d> WideAngleLens::pixelOf(const Eigen::Vector3d& d) const {
    const double len = d.norm();
    if (!(len > 0)) return std::nullopt;
    const double theta = std::acos(std::clamp(-d.z() / len, -1.0, 1.0));
    if (theta > halfFieldRad() + 1e-12) return std::nullopt;
    const double r = theta / halfFieldRad() * radiusPx();
    const double phi = std::atan2(d.y(), d.x());
    return Eigen::Vector2d(0.5 * width + r * std::cos(phi), 0.5 * height - r * std::sin(phi));
}

std::optional<Eigen::Vector3d> WideAngleLens::directionOf(const Eigen::Vector2d& px) const {
    const double dx = px.x() - 0.5 * width, dy = 0.5 * height - px.y();
    const double r = std::hypot(dx, dy);
    if (r > radiusPx() + 1e-9) return std::nullopt;
    const double theta = r / radiusPx() * halfFieldRad();
    const double phi = std::atan2(dy, dx);
    return Eigen::Vector3d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                           -std::cos(theta));
}

}  // namespace vitreo
