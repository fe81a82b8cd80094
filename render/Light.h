// Lights: the light pipe's spot lamp, an ambient / coaxial microscope light, a directional light.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vitreo::render {

/// How a spot's radiant intensity falls off with the angle theta from its axis.
enum class SpotProfile {
    /// I(theta) = I0 cos^n(theta) for theta < 90 degrees: a smooth beam, as from a fibre's end
    /// (n = 1: a Lambertian disc).
    CosineLobe,
    /// I0 inside (1 - falloff) of the cone's half angle, then falling linearly in the angle to 0
    /// at the half angle (the spot light of Mitsuba 3 and pbrt).
    Cone,
};

/// The exponent n of a cosine lobe whose intensity falls to a tenth of the axis's at half the
/// full angle `fullAngleDeg`: cos^n(theta_half) = 1/10. The published beam angles of light
/// pipes give the cone that is seen lit, which is where the light has fallen that far.
float cosineLobeExponent(float fullAngleDeg);

/// The lamp at the light pipe's tip, a disc of radius sourceRadiusMm facing along `direction`.
/// Irradiance at distance d (mm): E = I(theta) * colour / (d^2 + R^2): 1/d^2 far from the disc,
/// and on the axis exactly the irradiance of a Lambertian disc of that intensity at any
/// distance, so that it stays finite at the tip. Units are the caller's: intensity in W/sr
/// (or cd) makes E W/mm^2 (or lm/mm^2), and the images radiance in W/(sr mm^2).
struct SpotLight {
    Eigen::Vector3f position{0.0f, 0.0f, 0.0f};
    Eigen::Vector3f direction{0.0f, 0.0f, -1.0f};  // along the beam's axis (normalised on use)
    SpotProfile profile = SpotProfile::CosineLobe;
    float exponent = 3.5f;       // CosineLobe: n
    float coneAngleDeg = 70.0f;  // Cone: full opening angle
    float falloff = 0.2f;        // Cone: share of the half angle over which it fades to 0
    float intensity = 100.0f;    // I0, on the axis
    Eigen::Vector3f colour{1.0f, 1.0f, 1.0f};
    /// Radius of the emitting disc (mm): soft shadow edges grow with it (RenderSettings::
    /// areaLightSamples).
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

/// I(theta) / I0 for the spot's profile at cos(theta) from its axis (1 on the axis).
float spotProfile(const SpotLight& spot, float cosAngle);

/// The irradiance a spot gives at `p` on a surface facing it, without shadows: the law above,
/// as the shaders evaluate it (shaders/lights.glsl, lightIncident).
Eigen::Vector3f spotIrradiance(const SpotLight& spot, const Eigen::Vector3f& p);

struct Lights {
    std::vector<SpotLight> spots;                // at most kMaxSpotLights
    std::vector<DirectionalLight> directionals;  // at most kMaxDirectionalLights
    AmbientLight ambient;
    /// Light the globe's wall interreflects: the same irradiance at every point inside and
    /// from every direction alike (render/Interreflection.h computes it); 0 leaves it out.
    Eigen::Vector3f interreflection{0.0f, 0.0f, 0.0f};

    static constexpr int kMaxSpotLights = 2;
    static constexpr int kMaxDirectionalLights = 1;
};

}  // namespace vitreo::render
