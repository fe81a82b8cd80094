// The gel's density as the march reads it: per voxel, the four densities a trilinear lookup
// takes from one z layer, so that two image loads give all eight (shaders/volume_common.glsl).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace vitreo::render::impl {

/// Records span the grid plus one voxel before it along x and y and one before and after it
/// along z, each holding the density clamped to the grid (GL's clamp to edge): a point of
/// index space p in [-1, dims] reads records floor(p) + 1 and the one above it in z.
Eigen::Vector3i densityRecordDims(const Eigen::Vector3i& dims);

/// The records of layer z (0 <= z < densityRecordDims(dims).z()), four floats each, x fastest:
/// record (X, Y, z) holds the densities at (X-1, Y-1), (X, Y-1), (X-1, Y), (X, Y) of the grid's
/// layer z - 1, every index clamped to the grid. `density` is x-fastest, dims.prod() values.
void densityRecordLayer(const std::vector<float>& density, const Eigen::Vector3i& dims, int z,
                        std::vector<float>& out);

}  // namespace vitreo::render::impl
