// What the passes of one frame share: the validated inputs, the camera's matrices and the
// GPU state they draw from.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "render/Camera.h"
#include "render/Renderer.h"
#include "render/impl/FrameTargets.h"
#include "render/impl/GpuLights.h"
#include "render/impl/GpuVolume.h"
#include "render/impl/MeshDraw.h"
#include "render/impl/ShaderPrograms.h"

namespace vitreo::render::impl {

struct Frame {
    const GlFunctions& gl;
    const RenderSettings& settings;
    const TransferFunction& transfer;
    const Camera& camera;
    const AmbientLight& ambient;
    const Eigen::Vector3f& interreflection;  // Lights::interreflection
    ShaderPrograms& programs;
    const FrameTargets& targets;
    const GpuVolume& volume;
    const std::vector<MeshDraw>& meshes;

    /// The spots, then the directional lights; the shadow pass fills in their frusta.
    std::vector<GpuLight> lights;
    float aspect = 1;  // width / height
    Eigen::Matrix4f clipFromWorld = Eigen::Matrix4f::Identity();
    Eigen::Matrix4f worldFromClip = Eigen::Matrix4f::Identity();
    Eigen::Matrix4f indexFromWorld = Eigen::Matrix4f::Identity();  // identity without a gel
    // The label pass follows: the mesh pass also writes the first light's visibility.
    bool labels = false;
};

}  // namespace vitreo::render::impl
