// How a split solve's cut (core/SplitCut.cpp) follows the halves' timings from solve to
// solve.
#pragma once

#include <array>

namespace vitreo::core::impl {

/// Which way a split solve's cut should move for the next one, given the seconds the halves
/// below and above it worked (`busy`) and the block layers they hold: -1 (one layer down, to
/// shrink the lower half), +1 (up) or 0. It moves when the gap exceeds what a layer of the
/// busier half costs, so that the move narrows the gap.
int cutShiftWanted(const std::array<double, 2>& busy, const std::array<int, 2>& layers);

}  // namespace vitreo::core::impl
