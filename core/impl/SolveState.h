// The bytes an axis solve keeps per element (AxisScratch::state) and, in a split solve, the
// owner byte that names an element's half (see core/SplitSolve.cpp). Shared by the kernels
// (core/AxisSolve.cpp, core/SplitSolve.cpp), the cut (core/SplitCut.cpp) and the driver
// (core/ChainMailSolver.cpp), which counts the elements moved from these bytes.
#pragma once

#include <cstdint>

#include "core/ChainMail.h"

namespace vitreo::core::impl {

// Per-element solve state: bits 0-4 move count (saturating), bit 5 moved up, bit 6 moved
// down, bit 7 held (a sponsor at its target, or a pinned element).
inline constexpr uint8_t kCountMask = 0x1F;
inline constexpr uint8_t kUp = 0x20;
inline constexpr uint8_t kDown = 0x40;
inline constexpr uint8_t kSponsorBit = 0x80;

inline constexpr uint32_t kPageShift = AxisScratch::kPageShift;

// A split solve's owner byte per element: bit 0 its half, bit 1 set for the two layers of
// elements next to the cut (the only ones that can have a face neighbour in the other half).
// Only those edge elements route offers; the others take the plain neighbour visit, without a
// look at each neighbour's half.
inline constexpr uint8_t kHalfBit = 0x01;
inline constexpr uint8_t kEdgeBit = 0x02;

}  // namespace vitreo::core::impl
