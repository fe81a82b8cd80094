// Small value types shared by the core headers (kept free of OpenVDB and Eigen).
#pragma once

#include <array>
#include <cstdint>

namespace vitreo::core {

/// A point or offset in index space (voxel units) unless a name says otherwise.
using Vec3f = std::array<float, 3>;
/// Integer voxel coordinate (i, j, k) in index space.
using Coord3 = std::array<int32_t, 3>;

}  // namespace vitreo::core
