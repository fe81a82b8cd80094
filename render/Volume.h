// A dense block of density covering a grid's active voxels, ready to upload as a 3D texture.
// Building one from an openvdb::FloatGrid lives in render/VolumeFromGrid.h, so that this header
// (included by most of the renderer) stays free of OpenVDB.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <string>
#include <vector>

namespace vitreo::render {

struct VolumeData {
    /// Number of voxels along x, y, z; all zero for an empty grid.
    Eigen::Vector3i dims = Eigen::Vector3i::Zero();
    /// Densities, x fastest: density[x + dims.x() * (y + dims.y() * z)].
    std::vector<float> density;
    /// Maps the index (i, j, k) of a voxel's centre in `density` to world millimetres.
    Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();
    /// Largest density (0 for an empty volume).
    float maxDensity = 0.0f;

    bool empty() const { return dims.minCoeff() <= 0; }
    std::size_t voxelCount() const {
        return empty() ? 0 : std::size_t(dims.x()) * std::size_t(dims.y()) * std::size_t(dims.z());
    }
    float& at(int x, int y, int z) {
        return density[std::size_t(x) + std::size_t(dims.x()) * (y + std::size_t(dims.y()) * z)];
    }
    float at(int x, int y, int z) const {
        return density[std::size_t(x) + std::size_t(dims.x()) * (y + std::size_t(dims.y()) * z)];
    }
    /// Mean edge length of a voxel in world units (mm).
    float voxelSize() const;
    /// A volume of `dims` voxels set to `value`, voxel centres at worldFromIndex * (i, j, k).
    static VolumeData filled(const Eigen::Vector3i& dims, float value,
                             const Eigen::Affine3f& worldFromIndex);
};

/// Reads the float grid `gridName` (or the first float grid when empty) from a .vdb file.
/// Throws RenderError naming the file when it is missing, corrupt or has no such grid.
VolumeData loadVdbVolume(const std::string& path, const std::string& gridName = "");

}  // namespace vitreo::render
