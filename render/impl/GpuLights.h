// The lights as the shaders take them (shaders/lights.glsl): validated, normalised, with the
// shadow frustum that the shadow pass fills in.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "render/Light.h"

namespace vitreo::render::impl {

struct GpuLight {
    int type = 0;  // 0 spot, 1 directional (LIGHT_SPOT, LIGHT_DIRECTIONAL)
    Eigen::Vector3f position = Eigen::Vector3f::Zero(), direction = Eigen::Vector3f::UnitZ();
    Eigen::Vector3f radiance = Eigen::Vector3f::Zero();
    int profile = 0;                       // 0 cosine lobe, 1 cone (LIGHT_PROFILE_*)
    float exponent = 1;                    // cosine lobe: n
    float outerAngle = 0, innerAngle = 0;  // cone: half angle, and where the fade starts (rad)
    float sourceRadius = 0;
    bool wantsShadow = false, shadowed = false;
    Eigen::Matrix4f shadowClipFromWorld = Eigen::Matrix4f::Identity();
    Eigen::Vector3f shadowOrigin = Eigen::Vector3f::Zero();
    float shadowFar = 1, tanHalfFov = 1;
    /// The shadow map's view (the light looks down its -z) and projection.
    Eigen::Matrix4f shadowLightFromWorld = Eigen::Matrix4f::Identity();
    Eigen::Matrix4f shadowClipFromLight = Eigen::Matrix4f::Identity();
    /// Points of the spot's disc with a shadow map each (its soft shadow); 0: none, the
    /// shadow is the centre's map softened over a texel and a half.
    int areaSamples = 0;
};

/// The spots, then the directional lights. Throws ValueError for too many lights, a NaN or
/// infinity anywhere (the ambient light included), a zero direction or an out-of-range cone.
std::vector<GpuLight> gpuLights(const Lights& lights);

}  // namespace vitreo::render::impl
