// Elastic relaxation (Gibson 1997, "3D ChainMail", section 4): after a ChainMail solve the
// elements drift toward a state where every link offset lies inside the narrower equilibrium
// interval of its link (Material::eqMinDist / eqMaxDist / eqMaxShear, combined from both
// elements like the hard limits).
//
// Energy, per axis c and summed over the axes (each link counted once):
//   E = sum_links dist(o_c, [eqLo, eqHi])^2,   o_c = x_c(b) - x_c(a)
// One sweep moves every free element e by
//   dx_e = step / deg(e) * sum_{links of e} excess(o),
// i.e. Gibson's "average over the links of how far each offset lies outside its interval",
// which is a diagonally preconditioned gradient step (dx = -step * D^-1 grad E, D = 2 deg).
// With Jacobi updates (all deltas from the same old state) the preconditioned Hessian has
// eigenvalues in [0, 2], so 0 < step <= 1 never increases E (E is convex with a Lipschitz
// gradient); step = 0.5 decreases it strictly while anything is outside. Jacobi also removes
// the directional bias an in-place scan-order sweep has. Pinned elements (and the given held
// elements) keep their positions.
//
// Relaxation never breaks the hard limits that ChainMail established (Gibson 1997 relaxes
// within the min/max constraints): a sweep's moves are accepted unless a link would end up
// further outside its hard interval than before; such a link rejects the moves of both its
// elements, in deterministic rounds until no link objects (keepHardLimits). A rejected move is a
// smaller step on a subset of coordinates; with the bound above, E(x + S d) <= E(x) - step (1 -
// step) sum_S g^2 / D, so the energy still never increases.
//
// Sliding contact: an element against an instrument's surface is held only against entering
// it. Each axis is relaxed on its own, so the rule is applied per axis: a coordinate whose
// move would take the element into the surface (against the outward normal's component on
// that axis) is held, the others move freely, so the element slides along the surface and
// may leave it, and the sum of the moves never points inside (n . dx >= 0).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/Lattice.h"
#include "core/Material.h"

namespace vitreo::core {

struct RelaxOptions {
    int iterations = 10;
    float step = 0.5f;  ///< in (0, 1]
    bool parallel = true;
    /// Fill RelaxStats' energies (a pass over the lattice before and after, per axis); the
    /// moves are the same without.
    bool measureEnergy = true;
    /// Ascending elements that may lie out of equilibrium; empty: all. Every other element
    /// must have all its links inside their equilibrium intervals (an element at rest whose
    /// neighbours are at rest does), so that its move would be zero: then the sweeps visit
    /// these alone, with the same result.
    std::span<const uint32_t> candidates = {};
    /// Moves shorter than this (voxels) are not made: an element that close to equilibrium is
    /// at rest. 0: every move, down to float precision.
    float settle = 0.0f;
    /// When set, receives (ascending) every element that may still be out of equilibrium
    /// after the sweeps: those that wanted a move in some sweep (made or refused), and those
    /// that moved in the last sweep with their neighbours. The next relaxation's candidates are
    /// these plus what moved, was held or lost links in between (and their neighbours).
    std::vector<uint32_t>* unsettled = nullptr;
};

struct RelaxStats {
    int iterations = 0;
    double energyBefore = 0;
    double energyAfter = 0;
    float maxMove = 0;  ///< largest single-axis move of the last sweep, voxels
};

/// Elastic energy of the current state (see above), in voxel^2.
double elasticEnergy(const Lattice& lattice);

/// An element in contact with an instrument, and the surface's outward normal there.
struct SlidingContact {
    uint32_t element = 0;
    Vec3f normal{};
};

/// Runs `options.iterations` Jacobi sweeps. `held` elements stay put like pinned ones;
/// `sliding` ones move only along or away from their surface (see above). Throws ValueError
/// (nothing moved) for a bad step, negative iteration count or an out-of-range element.
RelaxStats relax(Lattice& lattice, const RelaxOptions& options = {},
                 std::span<const uint32_t> held = {}, std::span<const SlidingContact> sliding = {});

// ---- Kernels over plain arrays (one axis).

enum RelaxHold : uint8_t { kHold = 1, kNoDown = 2, kNoUp = 4 };

struct RelaxProblem {
    int axis = 0;
    size_t count = 0;
    const int32_t* neighbours = nullptr;
    const uint16_t* material = nullptr;
    const HalfLimits* limits = nullptr;      ///< equilibrium half limits, this axis
    const HalfLimits* hardLimits = nullptr;  ///< hard half limits, this axis (null: unchecked)
    /// Per element: kHold keeps its position; kNoDown / kNoUp forbid moves down / up.
    const uint8_t* hold = nullptr;
    const float* positions = nullptr;
    std::span<const uint32_t> candidates;  ///< RelaxOptions::candidates (empty: all)
    float settle = 0.0f;                   ///< RelaxOptions::settle
    uint8_t* unsettled = nullptr;          ///< per element: set where a move was wanted
};

/// Per-element Jacobi move for one sweep (0 for held elements; only the candidates' deltas are
/// written, the others must be 0 already); returns the largest |delta|.
float relaxationDeltas(const RelaxProblem& problem, float step, float* delta, bool parallel);

/// Zeroes the deltas of elements whose move could push one of their links further outside its
/// hard limits (see above). `accepted` is scratch of `problem.count` bytes. Returns how many
/// moves were rejected.
size_t keepHardLimits(const RelaxProblem& problem, float* delta, uint8_t* accepted, bool parallel);

/// Energy of one axis.
double axisEnergy(const RelaxProblem& problem);

}  // namespace vitreo::core
