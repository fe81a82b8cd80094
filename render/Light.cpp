#include "render/Light.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace vitreo::render {

float cosineLobeExponent(float fullAngleDeg) {
    const float half = 0.5f * fullAngleDeg * std::numbers::pi_v<float> / 180.0f;
    return std::log(0.1f) / std::log(std::cos(half));
}

float spotProfile(const SpotLight& spot, float cosAngle) {
    if (spot.profile == SpotProfile::Cone) {
        const float outer = 0.5f * spot.coneAngleDeg * std::numbers::pi_v<float> / 180.0f;
        const float inner = outer * (1.0f - spot.falloff);
        const float angle = std::acos(std::clamp(cosAngle, -1.0f, 1.0f));
        return std::clamp((outer - angle) / std::max(outer - inner, 1e-6f), 0.0f, 1.0f);
    }
    return cosAngle > 0.0f ? std::pow(cosAngle, spot.exponent) : 0.0f;
}

Eigen::Vector3f spotIrradiance(const SpotLight& spot, const Eigen::Vector3f& p) {
    const Eigen::Vector3f d = spot.position - p;
    const float dist2 = d.squaredNorm();
    const float cosAngle = -d.dot(spot.direction.normalized()) / std::sqrt(std::max(dist2, 1e-12f));
    const float r2 = spot.sourceRadiusMm * spot.sourceRadiusMm;
    return spot.colour *
           (spot.intensity * spotProfile(spot, cosAngle) / std::max(dist2 + r2, 1e-8f));
}

}  // namespace vitreo::render
