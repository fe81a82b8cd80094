// The inlined steps of an ordered axis solve (Enhanced ChainMail's largest violation first:
// see core/ChainMail.h), shared by the single-threaded kernel (core/AxisSolve.cpp) and the
// halves of a split solve (core/SplitSolve.cpp): offering a neighbour its new bound, visiting
// a moved element's neighbours, taking a popped item's target and moving an element. The hot
// ones are forced inline into the kernels, so that each kernel's target clone
// (core/KernelTarget.h) compiles them with its own instruction set and keeps the arrays in
// registers: a header, not a unit of its own, for that reason. Its functions have internal
// linkage (an unnamed namespace; only the two kernel units include this header), so that GCC
// compiles the kernels around them as around static functions of their own unit: with
// external (inline) linkage it generates longer code for the kernels' loops.
//
// Queue payload: the element index. The visit of a moved element examines all six
// neighbours, its sponsor's too: moving to that link's bound cannot violate it from the other
// side (when e moves up to the lower bound x_s + lo given sponsor s, the lower bound e then
// imposes on s is x_s + lo - hi <= x_s; shear: x_s - 2 sh), so the offer is refused by the
// first test, exactly on the solve's grid. Marking the sponsor's direction in the payload to
// skip it would save no instruction per move and add a data-dependent branch.
#pragma once

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/ChainMail.h"
#include "core/RadixQueue.h"
#include "core/impl/SolveState.h"

namespace vitreo::core::impl {
namespace {

/// Pops between an item's prefetch (prefetchUpcoming) and its visit.
inline constexpr uint32_t kPrefetchAhead = 6;

/// Radix-heap keys: the largest violation must come out first, and the bits of a positive
/// float are monotone in its value, so key = bits(+inf) - bits(v).
inline uint32_t keyOf(float violation) {
    return 0x7F800000u - std::bit_cast<uint32_t>(violation);
}

/// The arrays one axis solve reads and writes, passed by value into the inlined neighbour
/// visit so the pointers stay in registers (stores through them and into the queue cannot
/// alias a local copy).
struct AxisArrays {
    uint8_t* __restrict state;
    float* __restrict x;
    float* __restrict target;
    uint8_t* __restrict dirty;
    const int32_t* __restrict nbr;
    const uint16_t* __restrict mat;
    const HalfLimits* __restrict lim;
    float tol;
    const uint8_t* __restrict owner = nullptr;  ///< split solve: see kHalfBit, kEdgeBit
    HalfLimits loosest{};                       ///< AxisProblem::loosest
};

/// Pages can hold elements of both halves of a split solve: marked through an atomic byte
/// store (a plain store on common hardware).
inline void markDirty(uint8_t* dirty, uint32_t e) {
    std::atomic_ref<uint8_t> page(dirty[e >> kPageShift]);
    // Neighbouring pages' bytes share a cache line across the halves: write only the first
    // time, or the line would bounce between the cores on every push.
    if (!page.load(std::memory_order_relaxed)) page.store(1, std::memory_order_relaxed);
}

/// Held elements (sponsors and pinned ones) carry the state bit kSponsorBit and, in the
/// ordered solves, the tentative target +inf: every candidate then fails the lazy
/// decrease-key test |target - x| >= v, so the neighbour visit needs no separate test (nor the
/// state byte).
inline void hold(AxisScratch& scratch, uint32_t e) {
    scratch.state[e + 1] |= kSponsorBit;
    if (!scratch.target.empty()) {
        scratch.target[e] = std::numeric_limits<float>::infinity();
        scratch.held.push_back(e);
    }
    scratch.dirty[e >> kPageShift] = 1;
}

/// The single-threaded solve: no halves, no messages. kSplit: offers to the other half's
/// elements are routed to it; kSharedPages: the page marks are shared with another thread.
struct WholeAxis {
    static constexpr bool kSplit = false;
    static constexpr bool kSharedPages = false;
};

/// A split half's visit of an element none of whose neighbours is in the other half.
struct SplitInterior {
    static constexpr bool kSplit = false;
    static constexpr bool kSharedPages = true;
};

/// Offers element n the target `bound` (a move up when `Up`) from its sponsor. Queues `item`
/// (n's payload), with the key of the violation, when the offer beats n's current one.
/// Returns 1 when queued.
///
/// Lazy decrease-key: a neighbour already queued keeps its target unless the offer violates it
/// more (then the target is replaced and a second item queued; the first is skipped when popped
/// because its element has moved by then or carries the newer target). NaN (nothing queued)
/// takes any offer; +inf (held) refuses every one.
///
/// What wins makes the result independent of the order offers come in: an element that has
/// not moved takes an offer that violates its link beyond the tolerance, and one that has
/// moved any offer beyond its position. Each element ends at the furthest offer it received:
/// the least fixed point of "every moved element at the furthest bound its moved neighbours
/// set", a monotone map while all moves go one way, computed exactly on the solve's grid
/// (where two different offers never tie). Dijkstra's order only makes it cheap: with it no
/// offer comes after its element moved (from a start state inside the limits), so each element
/// moves once; any other order, as in the split solve, moves some twice to the same result.
template <bool Up, class Half, class Queue>
[[gnu::always_inline]] inline uint32_t offer(const AxisArrays a, int32_t n, float bound,
                                             uint32_t item, Queue& queue, Half&) {
    const float xn = a.x[n];
    const float v = Up ? bound - xn : xn - bound;
    // Written so that a NaN violation (a missing neighbour, n = -1: see Lattice::positions)
    // returns here, like none.
    if (!(v > a.tol) && !(v > 0 && (a.state[n] & kCountMask))) return 0;
    if (std::fabs(a.target[n] - xn) >= v) return 0;
    a.target[n] = bound;
    if constexpr (Half::kSharedPages) {
        markDirty(a.dirty, uint32_t(n));
    } else {
        a.dirty[uint32_t(n) >> kPageShift] = 1;
    }
    queue.push(keyOf(v), item);
    // Its row is read when it comes out, a wave front later: start the fetch now.
    __builtin_prefetch(a.nbr + size_t(n) * kDirections, 0, 1);
    return 1;
}

/// Examines the neighbours of element e, just moved to xe, and offers every one the target
/// that satisfies its link to e (see offer). Returns the number of pushes. In a split solve,
/// neighbours in the other half are sent their offers instead.
template <int Axis, bool Up, bool Exact = false, class Half, class Queue>
[[gnu::always_inline]] inline uint32_t queueNeighboursDir(const AxisArrays a, uint32_t e, float xe,
                                                          Queue& queue, Half& half) {
    const HalfLimits le = a.lim[a.mat[e]];
    const int32_t* row = a.nbr + size_t{e} * kDirections;
    // The furthest bound any neighbour's limits could give, per kind of link (the +axis one,
    // the -axis one, shear): see AxisProblem::loosest.
    const HalfLimits& w = a.loosest;
    const float reach[3] = {Up ? xe + (le.lo + w.lo) : xe + (le.hi + w.hi),
                            Up ? xe - (le.hi + w.hi) : xe - (le.lo + w.lo),
                            Up ? xe - (le.shear + w.shear) : xe + (le.shear + w.shear)};
    uint32_t pushes = 0;
#pragma GCC unroll 6
    for (int d = 0; d < kDirections; ++d) {
        const int32_t n = row[d];
        // A missing neighbour (-1) has a NaN position and material 0 (see Lattice::positions),
        // so offer() takes it for one not violated; only the split's routing tests for it.
        if (Half::kSplit && n < 0) continue;
        if constexpr (Exact) {
            // From an exact start n refuses every offer once it has moved this way (see
            // AxisProblem::exactStart), and a held n refuses all: skip them before their
            // material, limits and position are read. A missing neighbour's state is 0.
            if (a.state[n] & ((Up ? kUp : kDown) | kSponsorBit)) continue;
        } else if constexpr (!Half::kSplit) {
            // Not even the loosest neighbour could be pushed: n refuses (an offer must push
            // it beyond its position), whatever its material. Rounding is monotone, so the
            // test is exact. Skips the neighbours a move left behind, without their limits.
            // (Not where n may be in the other half of a split solve, whose thread moves it.)
            const float xn = a.x[n];
            const float r = reach[(d >> 1) == Axis ? (d & 1) : 2];
            if (!(Up ? r - xn > 0 : xn - r > 0)) continue;
        }
        const HalfLimits ln = a.lim[a.mat[n]];
        // The bound of n's allowed interval given e (which sits in direction d ^ 1 from n)
        // that e's move pushed: the lower one when e moved up, the upper one when it moved
        // down (a move cannot violate the other side more than before).
        float bound;
        if ((d >> 1) == Axis) {
            // d odd: n is e's -axis neighbour, lo <= xe - xn <= hi; d even: lo <= xn - xe <= hi.
            if constexpr (Up) {
                bound = (d & 1) ? xe - (le.hi + ln.hi) : xe + (le.lo + ln.lo);
            } else {
                bound = (d & 1) ? xe - (le.lo + ln.lo) : xe + (le.hi + ln.hi);
            }
        } else {
            const float sh = le.shear + ln.shear;
            bound = Up ? xe - sh : xe + sh;
        }
        const auto item = static_cast<uint32_t>(n);
        if constexpr (Half::kSplit) {
            if ((a.owner[n] & kHalfBit) != half.me) {
                half.send(item, bound);
                continue;
            }
        } else if constexpr (Half::kSharedPages) {
            // A split half's element without the edge bit: every neighbour is in its half.
            assert(n < 0 || (a.owner[n] & kHalfBit) == (a.owner[e] & kHalfBit));
        }
        pushes += offer<Up>(a, n, bound, item, queue, half);
    }
    return pushes;
}

template <int Axis, bool Exact, class Half, class Queue>
[[gnu::always_inline]] inline uint32_t queueNeighbours(const AxisArrays a, uint32_t e, float xe,
                                                       bool up, Queue& queue, Half& half) {
    return up ? queueNeighboursDir<Axis, true, Exact>(a, e, xe, queue, half)
              : queueNeighboursDir<Axis, false, Exact>(a, e, xe, queue, half);
}

/// Prefetches the data of the element that comes out `kPrefetchAhead` pops later: the pop
/// order is known a few items ahead, so their rows are fetched while this one works.
template <class Queue>
[[gnu::always_inline]] inline void prefetchUpcoming(const AxisArrays a, const Queue& queue) {
    if (uint32_t f = queue.upcoming(kPrefetchAhead); f != UINT32_MAX) {
        // A 24-byte row can straddle two cache lines.
        __builtin_prefetch(a.nbr + size_t{f} * kDirections);
        __builtin_prefetch(a.nbr + size_t{f} * kDirections + kDirections - 1);
        __builtin_prefetch(a.x + f);
        __builtin_prefetch(a.target + f);
        __builtin_prefetch(a.mat + f);
        __builtin_prefetch(a.state + f);
    }
}

/// The target of a popped item's element, taken (reset to NaN), or false for a superseded
/// item (its element moved since, and carries no target).
template <class Queue>
[[gnu::always_inline]] inline bool takeTarget(const AxisArrays a, const Queue& queue, uint32_t item,
                                              float& t) {
    prefetchUpcoming(a, queue);
    const uint32_t e = item;
    t = a.target[e];
    if (std::isnan(t)) return false;
    a.target[e] = std::numeric_limits<float>::quiet_NaN();
    return true;
}

/// Pops the next item: its element and target, or false for a superseded item.
template <class Queue>
[[gnu::always_inline]] inline bool popTarget(const AxisArrays a, Queue& queue, uint32_t& item,
                                             float& t) {
    item = static_cast<uint32_t>(queue.pop());
    return takeTarget(a, queue, item, t);
}

/// The radix queue's pushes inside a loop with no call in it (see RadixQueue::tryPop).
struct ReservedPushes {
    detail::RadixQueue& queue;
    [[gnu::always_inline]] void push(uint32_t key, uint32_t payload) {
        queue.pushReserved(key, payload);
    }
};

/// Moves element e, with state st, to t in direction `dir` and counts the move.
[[gnu::always_inline]] inline void moveTo(const AxisArrays a, uint32_t e, float t, uint8_t st,
                                          uint8_t dir, uint8_t& most) {
    a.x[e] = t;
    st |= dir;
    if ((st & kCountMask) != kCountMask) ++st;
    a.state[e] = st;
    // A first move is the rule; `most` counts only the others (the caller takes 1 for any).
    if ((st & kCountMask) != 1) [[unlikely]]
        most = std::max<uint8_t>(most, st & kCountMask);
}

/// The arrays of an ordered solve of `p` (owner: the halves of a split solve, or none).
inline AxisArrays orderedArrays(const AxisProblem& p, AxisScratch& scratch,
                                const uint8_t* owner = nullptr) {
    return {scratch.state.data() + 1,
            p.positions,
            scratch.target.data(),
            scratch.dirty.data(),
            p.neighbours,
            p.material,
            p.limits,
            p.tolerance,
            owner,
            p.loosest};
}

/// Holds the pinned elements, and moves the sponsors to their targets and holds them.
inline void placeSponsors(const AxisProblem& p, AxisScratch& scratch) {
    for (const uint32_t e : p.pinned) hold(scratch, e);
    for (size_t i = 0; i < p.sponsors.size(); ++i) {
        p.positions[p.sponsors[i]] = p.targets[i];
        hold(scratch, p.sponsors[i]);
    }
}

}  // namespace
}  // namespace vitreo::core::impl
