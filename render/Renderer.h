// The off-screen GLSL renderer: the lamp's shadow map over the instruments, the lamp's
// transmittance through the gel (a light-space 3D texture from a compute shader), the opaque
// meshes, then the gel ray-marched front to back over them, read back as sRGB RGBA.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "render/Camera.h"
#include "render/GlContext.h"
#include "render/Light.h"
#include "render/Mesh.h"
#include "render/TransferFunction.h"
#include "render/Volume.h"

namespace vitreo::render {

/// CV_8UC4 sRGB RGBA (alpha = 1 - transmittance of the pixel, linear), rows top-down; or
/// CV_32FC4 linear RGBA from Renderer::renderLinear.
using Image = cv::Mat;

struct RenderSettings {
    int width = 640;
    int height = 480;
    /// Ray-march step along camera rays, in voxels.
    float stepVoxels = 1.0f;
    /// Step of the march towards the lamp that fills the light volume, in voxels.
    float shadowStepVoxels = 3.0f;
    /// Light-volume resolution: the volume's dims divided down until the largest is at most
    /// this (each light volume voxel then covers 1, 2, ... grid voxels).
    int lightVolumeMaxDim = 64;
    int shadowMapSize = 1024;
    /// A spot with a source radius casts its soft shadow on the meshes as the mean of the hard
    /// shadows from this many points spread over its disc (each a shadow map of shadowMapSize
    /// up to 1024 texels square, 16 bits), 0..64; 0 for a hard shadow softened over 1.5 texels.
    int areaLightSamples = 32;
    /// Edge of the blocks of the empty-space-skipping occupancy grid, in voxels.
    int occupancyBlock = 8;
    /// Rays stop once every channel's transmittance falls below this.
    float minTransmittance = 1.0f / 512.0f;
    /// Linear RGBA behind everything (alpha 0: transparent where nothing is hit).
    Eigen::Vector4f background{0.0f, 0.0f, 0.0f, 0.0f};
    /// Count volume samples (slightly slower); see FrameStats::volumeSamples.
    bool countSamples = false;
};

/// Wall-clock milliseconds of the last frame's passes (after glFinish) and its sample count.
struct FrameStats {
    double shadowMapMs = 0, lightVolumeMs = 0, meshMs = 0, volumeMs = 0, readbackMs = 0;
    double labelMs = 0;  // the label pass with its read-back, when asked for
    double totalMs = 0;
    double volumeSamples = 0;  // only with RenderSettings::countSamples
    /// The last frame's shadow maps / light volumes held (the lights, the casters and the gel
    /// were as before), so they were not made again.
    bool shadowMapsReused = false, lightVolumesReused = false;
    /// Only part of the gel changed (the lights and casters as before), so only the light
    /// voxels whose rays towards the lamps cross it were made again.
    bool lightVolumesPartial = false;
};

/// The ground truth of a frame's pixels, from the geometry it drew (rows top-down, as the
/// image). The background (no surface) is id 0, visibility 0, depth +inf.
struct PixelLabels {
    cv::Mat id;          ///< CV_16UC1: MeshInstance::labelId of the first opaque surface
    cv::Mat visibility;  ///< CV_32FC1: the first light's visibility there past the shadow
                         ///< casters, the lookup that shades it; 1 without lights
    cv::Mat depthMm;     ///< CV_32FC1: that surface's depth along the camera's view axis
    cv::Mat gelOpacity;  ///< CV_32FC1: 1 - the gel's transmittance (mean of R, G, B) in front
};

class Renderer {
public:
    /// Compiles the shaders (throws GlError naming the shader file with the driver's log) and
    /// allocates the frame buffers. Throws ValueError for invalid settings (a zero or negative
    /// image size, a non-positive step).
    Renderer(GlContext& context, RenderSettings settings);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    const RenderSettings& settings() const;

    /// Uploads the gel (its density records and occupancy grid); nullptr or an empty volume
    /// removes it. A volume of the same dims as the last one is updated in place. Throws
    /// ValueError for inconsistent data.
    void setVolume(const VolumeData* volume);
    /// Throws ValueError for negative or non-finite coefficients.
    void setTransferFunction(const TransferFunction& transfer);
    /// Replaces the meshes. Uploads each mesh not on the GPU yet once (by Mesh::generation(),
    /// so a mesh changed in place needs Mesh::touch()) and frees the GPU copies of meshes the
    /// new instances no longer use; the meshes need not outlive the call. Throws ValueError
    /// for an invalid mesh or placement, IoError or InputError for a material's texture file,
    /// leaving the meshes as they were.
    void setMeshes(std::vector<MeshInstance> instances);

    /// Renders one frame: CV_8UC4 sRGB RGBA, and its labels when `labels` is given (an extra
    /// pass over the meshes). Throws ValueError for invalid lights or camera.
    Image render(const Camera& camera, const Lights& lights, PixelLabels* labels = nullptr);
    /// The same frame as CV_32FC4 linear RGBA (alpha = 1 - transmittance).
    Image renderLinear(const Camera& camera, const Lights& lights, PixelLabels* labels = nullptr);

    const FrameStats& lastFrameStats() const;

private:
    Image renderFrame(const Camera& camera, const Lights& lights, bool linear, PixelLabels* labels);
    struct State;
    std::unique_ptr<State> mState;
};

}  // namespace vitreo::render
