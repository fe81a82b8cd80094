// The gel as the renderer takes it: a dense block of densities on a regular grid placed in the
// world, ready to upload as a 3D texture. Where the densities come from (a simulation's sparse
// grid, a file) is the caller's business: the renderer depends on no grid library.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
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

}  // namespace vitreo::render
