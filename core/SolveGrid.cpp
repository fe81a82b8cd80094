// The grid a solve computes on (see "Exact arithmetic" in core/ChainMail.h): a power of two
// that leaves every position a solve writes a sum of grid values, exact in float.
#include <algorithm>
#include <cmath>

#include "core/ChainMail.h"

namespace vitreo::core {

float solveGrid(const Lattice& lattice, std::span<const Sponsor> sponsors) {
    // The largest coordinate a solve can produce: the lattice's extent, doubled for the
    // deformation, or a sponsor's target.
    float reach = 1;
    for (const VoxelBlock& b : lattice.blocks()) {
        for (int c = 0; c < 3; ++c) {
            reach = std::max(reach, 2.0f * std::max(std::abs(float(b.origin[c])),
                                                    std::abs(float(b.origin[c] + 8))));
        }
    }
    for (const Sponsor& s : sponsors) {
        for (int c = 0; c < 3; ++c) reach = std::max(reach, std::abs(s.target[c]));
    }
    // A float in [2^e, 2^(e+1)) has 2^(e - 23) for its last bit: the grid is 4 of those.
    return std::ldexp(1.0f, std::ilogb(reach) - kGridBits);
}

HalfLimits onGrid(const HalfLimits& l, float step) {
    HalfLimits g{std::ceil(l.lo / step) * step, std::floor(l.hi / step) * step,
                 std::floor(l.shear / step) * step};
    // A (nearly) rigid link whose limits fall between two grid points: the nearer one for both.
    if (g.lo > g.hi) g.lo = g.hi = std::nearbyint(0.5f * (l.lo + l.hi) / step) * step;
    return g;
}

}  // namespace vitreo::core
