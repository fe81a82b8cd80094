// Tearing: a link that the constraints of a solve (sponsors that conflict, pinned elements)
// force past its hard limits is not a state ChainMail can hold. Where the excess is beyond
// the link's tear margin (Material::tearStretch, tearShear) the link breaks: it is removed
// from the lattice on both sides (Lattice::tear) and recorded, so that every link still
// present holds its limits. The caller decides what happens to a link violated within its
// margin (Vitrectomy releases the instrument's hold on one of its elements and solves again).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/Lattice.h"

namespace vitreo::core {

/// A link outside its hard limits: between `element` and its neighbour in direction `dir`
/// (always a + direction: each link is listed once, from its lower element).
struct ViolatedLink {
    uint32_t element = 0;
    uint8_t dir = 0;
    float excess = 0;       ///< largest violation over the three axes, voxels
    bool pastTear = false;  ///< beyond the hard limit plus the tear margin on some axis
};

/// Every link violated by more than `tolerance` voxels, in element order. With `around`
/// non-empty only the links of those elements are examined (each still listed once).
std::vector<ViolatedLink> violatedLinks(const Lattice& lattice, float tolerance = 1e-4f,
                                        std::span<const uint32_t> around = {});

/// Tears the given links; returns how many were torn (links already gone are skipped).
size_t tearLinks(Lattice& lattice, std::span<const ViolatedLink> links);

}  // namespace vitreo::core
