// Lights: the light pipe's spot lamp, an ambient / coaxial microscope light, a directional light.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vitreo::render {

/// The lamp at the light pipe's tip. Irradiance falls with the square of the distance:
/// E = intensity * colour / d^2 (d in mm) inside the cone.
struct SpotLight {
    Eigen::Vector3f position{0.0f, 0.0f, 0.0f};
    Eigen::Vector3f direction{0.0f, 0.0f, -1.0f};  // along the cone's axis (normalised on use)
    float coneAngleDeg = 70.0f;                    // full opening angle of the cone
    /// Fraction of the cone's half angle over which the light fades to 0 at the edge
    /// (0: hard edge, 1: fades all the way from the axis).
    float falloff = 0.2f;
    float intensity = 100.0f;
    Eigen::Vector3f colour{1.0f, 1.0f, 1.0f};
    /// Radius of the emitting disc (mm): soft shadow edges grow with it (PCSS).
    float sourceRadiusMm = 0.25f;
    bool castsShadows = true;
};

/// Sunlight-like light from `directionToLight` (vdb_render's -light X,Y,Z,R,G,B).
struct DirectionalLight {
    Eigen::Vector3f directionToLight{0.3f, 0.3f, 1.0f};
    Eigen::Vector3f colour{0.7f, 0.7f, 0.7f};
    float intensity = 1.0f;
    bool castsShadows = true;
};

/// Light without shadows. Coaxial: from the camera, lighting what faces it (the microscope's
/// illumination); otherwise the same from every direction.
struct AmbientLight {
    Eigen::Vector3f colour{1.0f, 1.0f, 1.0f};
    float intensity = 0.0f;
    bool coaxial = false;
};

struct Lights {
    std::vector<SpotLight> spots;                // at most kMaxSpotLights
    std::vector<DirectionalLight> directionals;  // at most kMaxDirectionalLights
    AmbientLight ambient;

    static constexpr int kMaxSpotLights = 2;
    static constexpr int kMaxDirectionalLights = 1;
};

}  // namespace vitreo::render
