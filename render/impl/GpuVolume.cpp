// Uploading the gel: density, occupancy grid and light-volume storage.
#include "render/impl/GpuVolume.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "render/Error.h"
#include "render/Volume.h"
#include "render/impl/DensityRecords.h"
#include "render/impl/GlObjects.h"

namespace vitreo::render::impl {

namespace {

void validate(const GlFunctions& gl, const VolumeData& volume) {
    if (volume.density.size() != volume.voxelCount())
        throw ValueError("volume: density holds " + std::to_string(volume.density.size()) +
                         " values for " + std::to_string(volume.voxelCount()) + " voxels");
    if (!volume.worldFromIndex.matrix().allFinite() ||
        std::abs(volume.worldFromIndex.linear().determinant()) < 1e-20f)
        throw ValueError("volume: worldFromIndex must be finite and invertible");
    GLint max3d = 0;
    gl.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
    // The density records pad the grid by up to two voxels along an axis (DensityRecords.h).
    if (densityRecordDims(volume.dims).maxCoeff() > max3d)
        throw ValueError("volume: " + std::to_string(volume.dims.maxCoeff()) +
                         " voxels along an axis exceed the GL limit of " +
                         std::to_string(max3d - 2));
}

// Max density over each block of b^3 voxels plus an apron of `apron` voxels (what trilinear
// filtering at the march's samples can reach from a point of the block), so skipping a block
// below the cutoff is exact.
std::vector<float> occupancyGrid(const VolumeData& volume, int b, int apron,
                                 const Eigen::Vector3i& od) {
    const Eigen::Vector3i d = volume.dims;
    std::vector<float> occ(std::size_t(od.prod()), 0.0f);
    for (int bz = 0; bz < od.z(); ++bz)
        for (int by = 0; by < od.y(); ++by)
            for (int bx = 0; bx < od.x(); ++bx) {
                float m = 0.0f;
                const int z1 = std::min((bz + 1) * b - 1 + apron, d.z() - 1),
                          y1 = std::min((by + 1) * b - 1 + apron, d.y() - 1),
                          x1 = std::min((bx + 1) * b - 1 + apron, d.x() - 1);
                for (int z = std::max(bz * b - apron, 0); z <= z1; ++z)
                    for (int y = std::max(by * b - apron, 0); y <= y1; ++y) {
                        const float* row =
                            &volume.density[std::size_t(d.x()) * (y + std::size_t(d.y()) * z)];
                        for (int x = std::max(bx * b - apron, 0); x <= x1; ++x)
                            m = std::max(m, row[x]);
                    }
                occ[bx + std::size_t(od.x()) * (by + std::size_t(od.y()) * bz)] = m;
            }
    return occ;
}

}  // namespace

void GpuVolume::upload(const GlFunctions& gl, const VolumeData& volume, int occupancyBlock,
                       int occupancyApron, int lightVolumeMaxDim) {
    validate(gl, volume);
    const Eigen::Vector3i d = volume.dims;
    // The voxels that changed, exactly (float against float): the light volumes need making
    // again only where a ray towards a lamp crosses them (shaders/lightvolume.comp), and the
    // density records only in the layers that read them.
    Eigen::AlignedBox3i sinceLast;
    const bool inPlace = present && dims == d && densityRecords &&
                         worldFromIndex.matrix() == volume.worldFromIndex.matrix() &&
                         lastDensity.size() == volume.density.size();
    if (inPlace) {
        for (int z = 0; z < d.z(); ++z)
            for (int y = 0; y < d.y(); ++y) {
                const std::size_t row = std::size_t(d.x()) * (y + std::size_t(d.y()) * z);
                const float* now = &volume.density[row];
                const float* before = &lastDensity[row];
                for (int x = 0; x < d.x(); ++x)
                    if (now[x] != before[x]) sinceLast.extend(Eigen::Vector3i(x, y, z));
            }
        if (!sinceLast.isEmpty()) changed.extend(sinceLast);
    } else {
        allChanged = true;
    }
    lastDensity = volume.density;
    // Record layer Z reads grid layer Z - 1 (clamped): the layers from the first changed one
    // to the one after the last, and the padding layer beyond an edge that changed.
    const Eigen::Vector3i rd = densityRecordDims(d);
    int zFirst = 0, zLast = rd.z() - 1;
    if (inPlace) {
        if (sinceLast.isEmpty()) {
            zLast = -1;
        } else {
            zFirst = sinceLast.min().z() == 0 ? 0 : sinceLast.min().z() + 1;
            zLast = sinceLast.max().z() == d.z() - 1 ? rd.z() - 1 : sinceLast.max().z() + 1;
        }
    } else {
        if (densityRecords) gl.DeleteTextures(1, &densityRecords);
        densityRecords = makeTexture3D(gl, GL_RGBA32F, rd, GL_RGBA, GL_FLOAT, nullptr, GL_NEAREST);
    }
    gl.BindTexture(GL_TEXTURE_3D, densityRecords);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    std::vector<float> layer;
    for (int z = zFirst; z <= zLast; ++z) {
        densityRecordLayer(volume.density, d, z, layer);
        gl.TexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, z, rd.x(), rd.y(), 1, GL_RGBA, GL_FLOAT,
                         layer.data());
    }
    const int b = occupancyBlock;
    const Eigen::Vector3i od = (d.array() + b - 1) / b;
    const std::vector<float> occ = occupancyGrid(volume, b, occupancyApron, od);
    if (occupancy) gl.DeleteTextures(1, &occupancy);
    occupancy = makeTexture3D(gl, GL_R32F, od, GL_RED, GL_FLOAT, occ.data(), GL_NEAREST);
    // Light volumes: dims divided by the smallest integer that fits lightVolumeMaxDim.
    const int factor = std::max(1, (d.maxCoeff() + lightVolumeMaxDim - 1) / lightVolumeMaxDim);
    const Eigen::Vector3i ld = (d.array() + factor - 1) / factor;
    if (ld != lightVolumeDims || !lightVolume[0]) {
        gl.DeleteTextures(kMaxLights, lightVolume);
        gl.DeleteTextures(1, &inScatter);
        gl.DeleteTextures(1, &highlight);
        inScatter = makeTexture3D(gl, GL_RGBA32F, ld, GL_RGBA, GL_FLOAT, nullptr, GL_LINEAR);
        highlight = makeTexture3D(gl, GL_RGBA32F, ld, GL_RGBA, GL_FLOAT, nullptr, GL_LINEAR);
        for (int i = 0; i < kMaxLights; ++i)
            lightVolume[i] =
                makeTexture3D(gl, GL_RGBA32F, ld, GL_RGBA, GL_FLOAT, nullptr, GL_LINEAR);
        lightVolumeDims = ld;
    }
    dims = d;
    occupancyDims = od;
    worldFromIndex = volume.worldFromIndex;
    present = true;
    checkGl(gl, "volume upload");
}

void GpuVolume::release(const GlFunctions& gl) {
    GLuint tex[] = {densityRecords, occupancy, inScatter, highlight};
    gl.DeleteTextures(4, tex);
    gl.DeleteTextures(kMaxLights, lightVolume);
    *this = GpuVolume{};
}

}  // namespace vitreo::render::impl
