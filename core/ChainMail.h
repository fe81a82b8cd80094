// Enhanced ChainMail (Schill, Gibson, Bender, Maenner 1999) and Gibson's 3D ChainMail (1997).
//
// Per axis c every link (a, b) is a pair of difference constraints on the c-coordinates:
//   along the link axis:   lo <= x_b - x_a <= hi     (b the +c neighbour of a)
//   across it (shear):   -sh <= x_b - x_a <= sh
// with lo, hi, sh combined from both elements (see HalfLimits). Sponsors are moved to their
// targets; every other element is moved minimally, and only when a link to an already moved
// element (its sponsor) is violated, to the nearest bound of that link. Processing the largest
// violation first is Dijkstra's order, so each element moves at most once per axis and the
// result satisfies every link (Enhanced). As in the paper, an element reacts only to the
// violation a move causes: a neighbour is examined on the side the move pushed (its lower
// bound when the mover went up), so a solve from a state with every link inside its limits
// ends with every link inside its limits (unless sponsors pull one element both ways: such
// conflicts are counted); violations already present elsewhere are left. Gibson's
// first-moved-first-processed order (Classic) is exact for homogeneous material only and
// leaves violated links (holes and tears) otherwise.
// The three axes are independent problems and are solved separately (optionally in parallel);
// the deformation is their superposition.
//
// Exact arithmetic. A solve snaps the sponsors' targets to a grid of a power of two (see
// solveGrid) and the half limits inward onto it (lo up, hi and shear down: never looser).
// Every position a solve writes is then a sponsor's target plus a sum of link limits: a grid
// point, computed without rounding. Two chains of links that reach an element with the same
// value give the same float, so float rounding cannot reorder Dijkstra's pops (the grid is 4
// float steps at the largest coordinate, and violations differ by whole grid steps); each element
// moves at most once (from a state with every link inside its limits), the radix and heap
// queues give the same floats, and the result does not depend on the order the offers come
// in: the split solve on two threads (ChainMailSolver) gives the same bytes as one thread.
// From a state the solver knows to hold every link on its grid (Lattice::exactGrid, kept by
// the solves themselves) no offer can beat the one an element moved for, and the visits skip
// the neighbours that have moved already, as Gibson's ChainMail does (AxisProblem::exactStart).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "core/Lattice.h"
#include "core/Material.h"
#include "core/RadixQueue.h"
#include "core/Types.h"

namespace vitreo::core {

enum class Order {
    Enhanced,      ///< largest violation first, radix-heap queue (exact, monotone)
    EnhancedHeap,  ///< largest violation first, binary heap (the paper's choice)
    Classic,       ///< Gibson 1997: first moved, first processed; each element moved once
};

/// An element moved to a target position (index space). A grabbed element, or each element
/// an instrument pushes.
struct Sponsor {
    uint32_t element = 0;
    Vec3f target{};
};

struct SolveOptions {
    Order order = Order::Enhanced;
    /// Solve x, y, z concurrently, bit-identical to one thread. With two or three threads the
    /// other two axes run side by side, then the axis with the most to do is shared by both
    /// threads, split in two halves (when all its sponsors move the same way: see
    /// core/SplitSolve.cpp).
    bool parallelAxes = true;
    /// Lattices with fewer elements are not split (a thread's start costs more than the work).
    size_t splitMinElements = size_t{1} << 16;
    float tolerance = 1e-5f;  ///< violations up to this many voxels are accepted
};

struct SolveStats {
    std::array<uint64_t, 3> moves{};  ///< element moves per axis
    /// 1 for a single-threaded solve from a valid state; a split solve moves an element again
    /// when an offer from the other half comes after it moved (same result).
    std::array<uint32_t, 3> maxMovesPerElement{};
    std::array<uint64_t, 3> pushes{};     ///< queue insertions per axis
    std::array<uint64_t, 3> conflicts{};  ///< moves refused because they reversed an earlier one
    std::array<uint64_t, 3> peakQueue{};  ///< largest queue length per axis
    uint64_t elementsTouched = 0;         ///< elements moved on any axis (sponsors excluded)
    /// Axes solved from an exact start (AxisProblem::exactStart), their moved neighbours
    /// skipped; the others started from a state the solver could not vouch for.
    std::array<bool, 3> exactStart{};
    uint64_t totalMoves() const { return moves[0] + moves[1] + moves[2]; }
};

/// Result of checking every link against its hard limits.
struct LinkCheck {
    uint64_t links = 0;     ///< link-axis constraint pairs checked (3 per link)
    uint64_t violated = 0;  ///< pairs violated by more than the tolerance
    float maxExcess = 0;    ///< largest violation in voxels
};

/// Bits of float precision a solve's grid leaves below the largest coordinate it can reach.
inline constexpr int kGridBits = 21;
/// The grid a solve of these sponsors snaps to: 2^(e - 21) voxels, where 2^e <= r < 2^(e+1)
/// for r the larger of twice the lattice's extent from the origin and every target's
/// coordinates: 4 float steps at r (2^-13 voxel for a 128^3 lattice at the origin). Sums of
/// grid values below 2^(e+3) are exact.
float solveGrid(const Lattice& lattice, std::span<const Sponsor> sponsors);
/// Half limits moved inward onto the grid (see solveGrid).
HalfLimits onGrid(const HalfLimits& limits, float step);

/// Checks all links of the lattice on all three axes.
LinkCheck checkLinks(const Lattice& lattice, float tolerance = 1e-4f);

// ---- Kernel: one axis, plain arrays, no ownership.

/// One axis of a solve: positions of that axis, the link limits of that axis (per material,
/// HalfLimits), the sponsors and their targets on that axis.
struct AxisProblem {
    int axis = 0;
    size_t count = 0;
    const int32_t* neighbours = nullptr;  ///< 6 per element, Lattice::kNone where no link
    const uint16_t* material = nullptr;
    const HalfLimits* limits = nullptr;  ///< indexed by material
    std::span<const uint32_t> pinned;    ///< elements that never move (Lattice::pinnedElements)
    float* positions = nullptr;          ///< this axis, modified in place
    std::span<const uint32_t> sponsors;
    std::span<const float> targets;  ///< this axis, one per sponsor
    float tolerance = 1e-5f;
    /// Every position is on the solve's grid and every link holds its (grid) limits exactly,
    /// and the grid step exceeds the tolerance (Lattice::exactGrid). Then Dijkstra's order
    /// never brings an offer to an element after it moved (with exact arithmetic no later
    /// offer can beat the one it moved for), and the ordered solves skip the neighbours that
    /// moved the same way, or are held, without computing their bounds: what Gibson's
    /// ChainMail does, and the paper's "each element is moved once". The result is the same;
    /// from any other state an element takes every later offer beyond its position.
    bool exactStart = false;
    /// Over all materials: the largest lo, the smallest hi and the smallest shear half limit
    /// (on the solve's grid). A neighbour that even these would not push is skipped before
    /// its own limits are read; the defaults skip nothing.
    HalfLimits loosest{std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
};

struct AxisStats {
    uint64_t moves = 0;
    uint64_t pushes = 0;
    uint64_t conflicts = 0;
    uint64_t peakQueue = 0;
    uint32_t maxMovesPerElement = 0;
};

/// Reusable per-axis buffers (move counters and the queues). Elements are grouped in pages
/// of 512 consecutive indices; a solve marks the pages it touches, and the next prepare()
/// clears only those, so an axis with nothing to do costs nothing per element.
struct AxisScratch {
    static constexpr uint32_t kPageShift = 9;
    static constexpr size_t kPageSize = size_t{1} << kPageShift;
    /// Per element: move count, direction, sponsor bit; element e at e + 1, and state[0] (a
    /// missing neighbour's, index -1) stays 0, so a visit reads a neighbour's without a test.
    LargeVector<uint8_t> state;
    LargeVector<float> target;   ///< per element: tentative target while queued (NaN: none)
    std::vector<uint8_t> dirty;  ///< per page: touched by the last solve
    /// Elements held (+inf target) in the last solve, and whether it ran to its end: then every
    /// other target is NaN again (each queued element's is reset when it comes out), and the
    /// next prepare() resets only these instead of every touched page's.
    std::vector<uint32_t> held;
    bool targetsClean = false;
    detail::RadixQueue radix;
    alignas(64) detail::RadixQueue radix2;  ///< the second half's, in a split solve
    detail::HeapQueue heap;
    std::vector<uint32_t> fifo;
    size_t bytesUsed() const;
    /// Sizes the buffers for `count` elements (with tentative targets or without) and clears
    /// what the last solve left.
    void prepare(size_t count, bool targets);
};

/// Solves one axis in place. `scratch.state[e + 1]` holds afterwards the number of moves of
/// element e in its low 5 bits (until the next prepare()).
AxisStats solveAxis(Order order, const AxisProblem& problem, AxisScratch& scratch);

/// solveAxis(Order::Enhanced, ...) that also appends every queue operation to `trace` (see
/// detail::TracingQueue): for benchmarks that time the queues alone on a real solve's sequence.
AxisStats solveAxisTraced(const AxisProblem& problem, AxisScratch& scratch,
                          std::vector<uint64_t>& trace);

// ---- The solver that owns scratch buffers between solves.

class ChainMailSolver {
public:
    explicit ChainMailSolver(SolveOptions options = {}) : options_(options) {}

    /// Moves the sponsors to their targets and propagates. Throws ValueError, with the lattice
    /// untouched, for an empty lattice, a sponsor out of range, removed, or listed twice, or a
    /// non-finite target.
    SolveStats solve(Lattice& lattice, std::span<const Sponsor> sponsors);

    const SolveOptions& options() const { return options_; }
    void setOptions(const SolveOptions& options) { options_ = options; }
    /// Bytes of the scratch buffers (after a solve: per-element counters plus queue peaks).
    size_t scratchBytes() const;
    /// Split solves so far, and those left to one thread after all because the sponsors'
    /// visits found links to push the other way or no thread could be started (bit-identical
    /// results either way).
    uint64_t splitSolves() const { return splitSolves_; }
    uint64_t splitRetries() const { return splitRetries_; }
    /// The next split's cut, in block layers from the sponsors' median (moved by the halves'
    /// timings; the results do not depend on it).
    int splitCutShift() const { return splitShift_; }

private:
    /// Throws ValueError, before anything is modified, for the input solve() rejects.
    void checkInput(const Lattice& lattice, std::span<const Sponsor> sponsors);
    /// Solves the three axes: in turn, side by side, or with one split between two threads.
    void solveAxes(const Lattice& lattice, const std::array<AxisProblem, 3>& problems,
                   std::span<const uint32_t> ids, const std::array<std::vector<float>, 3>& targets,
                   std::array<AxisStats, 3>& axisStats);
    /// Axis `split` shared by two threads, after the other two (see core/SplitSolve.cpp).
    void solveWithSplit(int split, const std::array<AxisProblem, 3>& problems,
                        std::array<AxisStats, 3>& axisStats);
    /// The axis to split between two threads (and owner_ set for it), or -1
    /// (core/SplitCut.cpp).
    int splitAxis(const Lattice& lattice, std::span<const uint32_t> ids,
                  const std::array<std::vector<float>, 3>& targets);

    SolveOptions options_;
    std::array<AxisScratch, 3> scratch_;
    LargeVector<uint8_t> owner_;  ///< per element: its half in a split solve
    std::vector<uint64_t> seen_;  ///< one bit per element, all clear between solves
    std::array<int64_t, 4> ownerKey_{-1, -1, -1, -1};  ///< lattice, axis, median, blocks
    int ownerCut_ = INT32_MIN;  ///< the cut owner_ was computed for (INT32_MIN: none)
    int splitShift_ = 0;        ///< the cut's shift from the sponsors' median, in block layers
    int splitLean_ = 0;         ///< the last split's cutShiftWanted
    std::array<int, 2> splitLayers_{};  ///< block layers below and above the cut
    uint64_t splitSolves_ = 0, splitRetries_ = 0;
    bool splitUp_ = true;
};

/// One-shot convenience over ChainMailSolver.
SolveStats solve(Lattice& lattice, std::span<const Sponsor> sponsors,
                 const SolveOptions& options = {});

}  // namespace vitreo::core
