// Validating the lights and converting them into the shaders' terms.
#include "render/impl/GpuLights.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "render/Error.h"

namespace vitreo::render::impl {

namespace {

constexpr float kShadowedShare = 0.05f;

void checkFinite(bool ok, const std::string& what) {
    if (!ok) throw ValueError("lights: " + what + " must be finite (got NaN or infinity)");
}

GpuLight spotLight(const SpotLight& l) {
    checkFinite(l.position.allFinite(), "spot light position");
    checkFinite(l.direction.allFinite(), "spot light direction");
    checkFinite(l.colour.allFinite() && std::isfinite(l.intensity),
                "spot light colour and intensity");
    checkFinite(std::isfinite(l.coneAngleDeg) && std::isfinite(l.falloff) &&
                    std::isfinite(l.sourceRadiusMm) && std::isfinite(l.exponent),
                "spot light cone angle, falloff, exponent and source radius");
    if (l.direction.norm() == 0.0f) throw ValueError("lights: spot light direction is zero");
    if (!(l.coneAngleDeg > 0.0f && l.coneAngleDeg < 180.0f))
        throw ValueError("lights: spot cone angle must be in (0, 180) degrees");
    if (!(l.exponent >= 0.0f && l.exponent <= 10000.0f))
        throw ValueError("lights: spot lobe exponent must be in [0, 10000]");
    if (l.falloff < 0.0f || l.falloff > 1.0f || l.sourceRadiusMm < 0.0f || l.intensity < 0.0f)
        throw ValueError("lights: spot falloff must be in [0, 1], radius and intensity >= 0");
    GpuLight g;
    g.type = 0;
    g.position = l.position;
    g.direction = l.direction.normalized();
    g.radiance = l.colour * l.intensity;
    g.profile = l.profile == SpotProfile::Cone ? 1 : 0;
    g.exponent = l.exponent;
    float reach;  // half angle beyond which the light is negligible (rad)
    if (l.profile == SpotProfile::Cone) {
        g.outerAngle = 0.5f * l.coneAngleDeg * std::numbers::pi_v<float> / 180.0f;
        g.innerAngle = g.outerAngle * (1.0f - l.falloff);
        reach = g.outerAngle;
    } else {
        // Where cos^n falls to 5 % of the axis (all of the hemisphere for small n): beyond,
        // the weak light is left unshadowed, so that the map's texels go where shadows show.
        reach = l.exponent > 0.0f ? std::acos(std::pow(kShadowedShare, 1.0f / l.exponent))
                                  : 0.5f * std::numbers::pi_v<float>;
    }
    g.sourceRadius = l.sourceRadiusMm;
    g.wantsShadow = l.castsShadows;
    // The shadow frustum: the beam with a margin (the disc's points see past its edge), short of
    // the 90 degrees where a perspective projection breaks down (light beyond it is unshadowed).
    g.tanHalfFov = std::tan(std::min(reach * 1.1f + 0.02f, 1.45f));
    return g;
}

GpuLight directionalLight(const DirectionalLight& l) {
    checkFinite(l.directionToLight.allFinite(), "directional light direction");
    checkFinite(l.colour.allFinite() && std::isfinite(l.intensity),
                "directional light colour and intensity");
    if (l.directionToLight.norm() == 0.0f)
        throw ValueError("lights: directional light direction is zero");
    GpuLight g;
    g.type = 1;
    g.direction = l.directionToLight.normalized();
    g.radiance = l.colour * l.intensity;
    g.wantsShadow = l.castsShadows;
    return g;
}

}  // namespace

std::vector<GpuLight> gpuLights(const Lights& lights) {
    if (lights.spots.size() > std::size_t(Lights::kMaxSpotLights) ||
        lights.directionals.size() > std::size_t(Lights::kMaxDirectionalLights))
        throw ValueError("lights: at most " + std::to_string(Lights::kMaxSpotLights) +
                         " spot and " + std::to_string(Lights::kMaxDirectionalLights) +
                         " directional lights");
    std::vector<GpuLight> out;
    for (const SpotLight& l : lights.spots) out.push_back(spotLight(l));
    for (const DirectionalLight& l : lights.directionals) out.push_back(directionalLight(l));
    checkFinite(lights.ambient.colour.allFinite() && std::isfinite(lights.ambient.intensity),
                "ambient light");
    checkFinite(lights.interreflection.allFinite(), "interreflected light");
    if (lights.interreflection.minCoeff() < 0.0f)
        throw ValueError("lights: the interreflected irradiance must be >= 0");
    return out;
}

}  // namespace vitreo::render::impl
