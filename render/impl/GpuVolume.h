// The gel on the GPU: its density records, the occupancy grid for empty-space skipping, and
// the per-frame light volumes (one per light slot) with the in-scatter and highlight volumes.
#pragma once

#include <Eigen/Geometry>
#include <vector>

#include "render/impl/GlFunctions.h"
#include "render/impl/TextureUnits.h"

namespace vitreo::render {
struct VolumeData;
}

namespace vitreo::render::impl {

struct GpuVolume {
    bool present = false;
    // The density as trilinear records (DensityRecords.h; RGBA32F, read as an image: llvmpipe
    // samples textures through a function call, but inlines image loads).
    GLuint densityRecords = 0;
    GLuint occupancy = 0;
    GLuint lightVolume[kMaxLights] = {};
    // The lamps' light scattered towards the eye, per light voxel; with one lamp its alpha is
    // the highlight's sum over the channels (shaders/inscatter.comp).
    GLuint inScatter = 0;
    GLuint highlight = 0;  // the light reflected off gel surfaces towards the eye (2+ lamps)
    Eigen::Vector3i dims = Eigen::Vector3i::Zero(), occupancyDims = Eigen::Vector3i::Ones();
    Eigen::Vector3i lightVolumeDims = Eigen::Vector3i::Zero();
    Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();
    /// What changed since the light volumes were last made: everything (a new grid, other
    /// dims or placement), or the voxels in `changed` (index space, inclusive; empty when
    /// nothing did). The light volumes' pass consumes it (markLightVolumesMade).
    bool allChanged = true;
    Eigen::AlignedBox3i changed;
    std::vector<float> lastDensity;  // the last upload's densities, to find what changed

    /// Uploads a non-empty `volume` (in place when its dims are those of the last one), with
    /// occupancy blocks of `occupancyBlock` voxels (each the maximum over the block and
    /// `occupancyApron` voxels around it) and light volumes of at most
    /// `lightVolumeMaxDim` voxels along an axis. Throws ValueError for inconsistent data or
    /// dims beyond the GL limit, before anything changes.
    void upload(const GlFunctions& gl, const VolumeData& volume, int occupancyBlock,
                int occupancyApron, int lightVolumeMaxDim);
    void release(const GlFunctions& gl);
    void markLightVolumesMade() {
        allChanged = false;
        changed.setEmpty();
    }
};

}  // namespace vitreo::render::impl
