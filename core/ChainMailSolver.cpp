#include "core/ChainMail.h"

#include <tbb/global_control.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>

#include "core/Error.h"
#include "core/KernelTarget.h"

namespace vitreo::core {

namespace {

// Per-element solve state: bits 0-4 move count (saturating), bit 5 moved up, bit 6 moved
// down, bit 7 held (a sponsor at its target, or a pinned element).
constexpr uint8_t kCountMask = 0x1F;
constexpr uint8_t kUp = 0x20;
constexpr uint8_t kDown = 0x40;
constexpr uint8_t kSponsorBit = 0x80;

constexpr uint32_t kPageShift = AxisScratch::kPageShift;
constexpr uint32_t kPrefetchAhead = 6;

// Queue payload: the element index. The visit of a moved element examines all six
// neighbours, its sponsor's too: moving to that link's bound cannot violate it from the other
// side (when e moves up to the lower bound x_s + lo given sponsor s, the lower bound e then
// imposes on s is x_s + lo - hi <= x_s; shear: x_s - 2 sh), so the offer is refused by the
// first test, exactly on the solve's grid. An earlier version carried the sponsor's direction
// in the payload's top bits to skip it: the same instructions per move (cachegrind), and a
// data-dependent branch more; without it vitreo_bench_core enhanced ran 3.4 % faster (median
// per-round ratio of 16 interleaved rounds on a 2-core Skylake-SP).

struct Interval {
    float lo, hi;
};

/// Allowed interval of element e's coordinate given its sponsor s, which sits in direction d
/// from e. `l` holds the link limits combined from both elements.
inline Interval allowed(int axis, int d, float xs, float lo, float hi, float sh) {
    if ((d >> 1) == axis) {
        // d even: s is the +axis neighbour, lo <= xs - xe <= hi; d odd: lo <= xe - xs <= hi.
        return (d & 1) ? Interval{xs + lo, xs + hi} : Interval{xs - hi, xs - lo};
    }
    return {xs - sh, xs + sh};
}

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

// A split solve's owner byte per element: bit 0 its half, bit 1 set for the two layers of
// elements next to the cut (the only ones that can have a face neighbour in the other half).
// Only those edge elements route offers; the others take the plain neighbour visit, without a
// look at each neighbour's half.
constexpr uint8_t kHalfBit = 0x01;
constexpr uint8_t kEdgeBit = 0x02;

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
void hold(AxisScratch& scratch, uint32_t e) {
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
AxisArrays orderedArrays(const AxisProblem& p, AxisScratch& scratch,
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
void placeSponsors(const AxisProblem& p, AxisScratch& scratch) {
    for (const uint32_t e : p.pinned) hold(scratch, e);
    for (size_t i = 0; i < p.sponsors.size(); ++i) {
        p.positions[p.sponsors[i]] = p.targets[i];
        hold(scratch, p.sponsors[i]);
    }
}

/// Largest-violation-first solve of one axis (Dijkstra's order on the link constraints).
///
/// Every queued element carries a tentative target: the position that satisfies its link to
/// the sponsor with the largest violation seen so far (lazy decrease-key: a weaker candidate,
/// e.g. from a neighbour in the same wave front, is never queued). In an exact solve a
/// sponsor never moves again once it has moved (popped keys are monotone), so the target
/// computed at push time is still the one the sponsor demands at pop time; when a start state
/// was invalid and a sponsor does move again, it re-queues its neighbours with their new,
/// larger violations, which replace the old targets. Keeping the target avoids reloading the
/// sponsor at pop time; the queue payload is the element index alone.
template <int Axis, bool Exact, class Queue>
VITREO_KERNEL AxisStats solveOrdered(const AxisProblem& p, AxisScratch& scratch, Queue& queue) {
    const AxisArrays a = orderedArrays(p, scratch);
    WholeAxis whole;
    queue.clear();
    placeSponsors(p, scratch);
    // Counters kept out of the loop's registers: every pushed item is popped (the queue runs
    // empty), so pushes = moves + superseded items + conflicts; the queue keeps its own peak;
    // only second moves update `most`.
    uint64_t moves = 0, superseded = 0, conflicts = 0;
    uint8_t most = 0;

    // A sponsor can move either way; both of its bounds are checked.
    for (const uint32_t s : p.sponsors) {
        queueNeighbours<Axis, Exact>(a, s, a.x[s], true, queue, whole);
        queueNeighbours<Axis, Exact>(a, s, a.x[s], false, queue, whole);
    }

    // One popped item: its element moved to the target and its neighbours visited.
    auto visit = [&](uint32_t item, float t, auto& pushes) __attribute__((always_inline)) {
        const uint32_t e = item;
        const uint8_t st = a.state[e];
        const uint8_t dir = t > a.x[e] ? kUp : kDown;
        if (st & (dir ^ (kUp | kDown))) [[unlikely]] {
            // Never pull back an element another sponsor moved the other way (the sponsors'
            // targets conflict; the violated link is left for checkLinks to report).
            ++conflicts;
            return;
        }
        moveTo(a, e, t, st, dir, most);
        ++moves;
        queueNeighbours<Axis, Exact>(a, e, t, dir == kUp, pushes, whole);
    };
    if constexpr (std::is_same_v<Queue, detail::RadixQueue>) {
        ReservedPushes reserved{queue};
        for (;;) {
            uint64_t raw;
            while (queue.tryPop(raw)) {
                const auto item = static_cast<uint32_t>(raw);
                float t;
                if (!takeTarget(a, queue, item, t)) [[unlikely]] {
                    ++superseded;
                    continue;
                }
                visit(item, t, reserved);
            }
            queue.prepare();
            if (queue.empty()) break;
        }
    } else {
        while (!queue.empty()) {
            uint32_t item;
            float t;
            if (!popTarget(a, queue, item, t)) [[unlikely]] {
                ++superseded;
                continue;
            }
            visit(item, t, queue);
        }
    }
    scratch.targetsClean = true;  // the queue ran empty: every popped target is NaN again
    AxisStats stats;
    stats.moves = moves;
    stats.pushes = moves + superseded + conflicts;
    stats.conflicts = conflicts;
    stats.peakQueue = queue.peak();
    stats.maxMovesPerElement = std::max<uint8_t>(most, moves > 0 ? 1 : 0);
    return stats;
}

// ---- One axis on two threads.
//
// The lattice is cut by a plane into two halves, each with its own queue and stepped by one
// thread at a time (see SplitTeam); an offer to an element of the other half travels as a
// message through a ring. The halves never synchronise on keys: since a solve whose moves all
// go one way ends at the same fixed point whatever order it meets the offers in (see offer),
// the result is the single-threaded one bit for bit. Order only costs work: an offer that
// arrives after its element moved moves it again (counted in maxMovesPerElement), so a half
// that runs far ahead of the other waits for it (kLead), a hint that needs no handshake. A
// solve with moves both ways (sponsors pulling apart, or a start state with violated links
// next to a sponsor) is not monotone, and is left to one thread.
//
// Only one axis is split: the pacing couples the halves, so a split runs at the pace of the
// slower core while it lasts. Measured (vitreo_bench_core enhanced_3axis_parallel, interleaved
// runs on the shared 2-core machine): all three axes split, their halves stepped in turn by
// each thread, gave 1.42x against 1.63x for one split and two whole axes.

struct SplitMessage {
    uint32_t item;  ///< the element, as queued
    float bound;
};

struct SplitShared {
    static constexpr uint64_t kRing = uint64_t{1} << 14;  // messages in flight per direction
    struct alignas(64) Side {
        std::atomic<uint64_t> sent{0};       ///< messages sent to the other half
        std::atomic<uint64_t> published{0};  ///< (idle << 63) | messages drained from the other
        std::atomic<uint32_t> clock{0};      ///< the last key popped (a hint, see kLead)
    };
    /// How far (in keys) a half may run ahead of the other. Offers come late only to a half
    /// that is ahead; each such offer moves an element again and its wave behind it, so a half
    /// that gets far ahead (the other one descheduled on a busy machine) mostly makes work. 2^16
    /// keys are 1/128 of a violation (a float's 23 bits of mantissa), about one layer of a wave.
    static constexpr uint32_t kLead = uint32_t{1} << 16;
    std::array<Side, 2> side;
    std::array<std::unique_ptr<SplitMessage[]>, 2> outbox;  // rings, written by their side
    std::atomic<bool> failed{false};  ///< a half threw: the other stops waiting for it
};

inline void cpuRelax(uint32_t& spins) {
    if (++spins < 256) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
    } else {
        std::this_thread::yield();  // the machine is shared: let the other half run
    }
}

/// A batch's offers to the other half of a split solve, sent after the batch.
struct SplitOutgoing {
    static constexpr bool kSplit = true;
    static constexpr bool kSharedPages = true;
    static constexpr int kBatch = 64;  ///< pops per batch
    explicit SplitOutgoing(uint8_t half) : me(half) {}
    const uint8_t me;
    uint32_t count = 0;
    // Up to one per neighbour of each pop; left uninitialised: `count` says what it holds.
    std::array<SplitMessage, kBatch * kDirections> messages;
    [[gnu::always_inline]] void send(uint32_t item, float bound) {
        messages[count++] = {item, bound};
    }
};

/// One half of a split solve: moves only `Up` (or only down). Aligned so that the two halves'
/// counters, written on every push, never share a cache line.
template <int Axis, bool Up>
class alignas(64) SplitHalf {
public:
    static constexpr bool kSplit = true;
    static constexpr bool kSharedPages = true;
    static constexpr uint64_t kIdle = uint64_t{1} << 63;
    static constexpr int kBatch = SplitOutgoing::kBatch;
    SplitHalf(SplitShared& shared, int me, const AxisArrays& a, detail::RadixQueue& queue)
        : me(uint8_t(me)),
          shared_(shared),
          mine_(shared.side[me]),
          other_(shared.side[1 - me]),
          outbox_(shared.outbox[me].get()),
          inbox_(shared.outbox[1 - me].get()),
          a_(a),
          queue_(queue) {}

    const uint8_t me;

    /// Sends an offer to the other half. Never waits: with the ring full the message is held
    /// until there is room, for the other half may be stepped by this same thread.
    void send(uint32_t item, float bound) {
        if (sent_ - drainedByOther_ >= SplitShared::kRing) drainedByOther_ = drainedByOther();
        if (held_.empty() && sent_ - drainedByOther_ < SplitShared::kRing) {
            outbox_[sent_ & (SplitShared::kRing - 1)] = {item, bound};
            ++sent_;
        } else {
            held_.push_back({item, bound});
        }
    }

    /// What a step did: a batch of pops (kWorked), nothing because the half is idle or ahead
    /// of the other (kWaiting), or nothing ever again: both halves are idle with every message
    /// drained, or a thread failed (kDone).
    enum class Step { kWorked, kWaiting, kDone };

    /// Drains the inbox and, unless the half must wait, runs a batch of pops. Either thread
    /// may step a half, one at a time (see SplitTeam).
    VITREO_KERNEL Step step() {
        if (done_) return Step::kDone;
        sendHeld();
        pushes_ += drain();
        if (queue_.empty()) {
            flush();
            const bool idle = held_.empty();
            publish(idle);
            // Both idle, and each has drained all the other sent: nothing can wake either.
            const uint64_t theirs = other_.published.load(std::memory_order_acquire);
            if (idle && (theirs & kIdle) && (theirs & ~kIdle) == sent_ &&
                other_.sent.load(std::memory_order_acquire) == drained_) {
                done_ = true;
            }
            if (shared_.failed.load(std::memory_order_relaxed)) done_ = true;
            return done_ ? Step::kDone : Step::kWaiting;
        }
        publish(false);
        const uint32_t clock = queue_.floorKey();
        if (clock != clock_) mine_.clock.store(clock_ = clock, std::memory_order_relaxed);
        if (clock > SplitShared::kLead &&
            clock - SplitShared::kLead > other_.clock.load(std::memory_order_relaxed) &&
            !(other_.published.load(std::memory_order_relaxed) & kIdle) &&
            !shared_.failed.load(std::memory_order_relaxed)) {
            return Step::kWaiting;
        }
        // A run of pops between looks at the inbox: a message costs a cache line moving from
        // core to core, so offers are sent and read in batches. Timed (the time-stamp counter:
        // a few cycles), so the solver can move the cut toward the half that cost less: the
        // halves' costs per element differ with the material, and a core's speed with the
        // load of a shared machine.
        const uint64_t start = ticks();
        uint64_t moves = 0, pushes = 0;
        batch(moves, pushes, most_);
        moves_ += moves;
        pushes_ += pushes;
        flush();
        busy_ += ticks() - start;
        return Step::kWorked;
    }

    /// The half's counters, once done.
    AxisStats stats() const {
        AxisStats stats;
        stats.moves = moves_;
        stats.pushes = pushes_;
        stats.peakQueue = queue_.peak();
        stats.maxMovesPerElement = std::max<uint8_t>(most_, moves_ > 0 ? 1 : 0);
        return stats;
    }

    /// The time its batches took, in time-stamp counter ticks (or nanoseconds).
    double busy() const { return double(busy_); }

private:
    /// Up to kBatch pops and their visits. A loop with no call in it (see
    /// RadixQueue::tryPop): offers to the other half are held in `outgoing` and sent after it.
    /// Locals, not members: the byte stores of the loop could alias any member, which the
    /// compiler would then reload on every move.
    [[gnu::always_inline]] void batch(uint64_t& movesOut, uint64_t& pushesOut, uint8_t& most) {
        const AxisArrays a = a_;
        detail::RadixQueue& queue = queue_;
        ReservedPushes reserved{queue};
        SplitOutgoing outgoing(me);
        uint64_t moves = 0, pushes = 0;
        int budget = kBatch;
        for (;;) {
            uint64_t raw;
            while (budget > 0 && queue.tryPop(raw)) {
                --budget;
                const auto item = static_cast<uint32_t>(raw);
                float t;
                if (!takeTarget(a, queue, item, t)) continue;
                // Every move goes `Up`: no offer the other way exists to conflict with.
                const uint32_t e = item;
                moveTo(a, e, t, a.state[e], Up ? kUp : kDown, most);
                ++moves;
                if (a.owner[e] & kEdgeBit) [[unlikely]] {
                    pushes += queueNeighboursDir<Axis, Up>(a, e, t, reserved, outgoing);
                } else {
                    SplitInterior interior;
                    pushes += queueNeighboursDir<Axis, Up>(a, e, t, reserved, interior);
                }
            }
            if (budget == 0) break;
            queue.prepare();
            if (queue.empty()) break;
        }
        for (uint32_t i = 0; i < outgoing.count; ++i) {
            send(outgoing.messages[i].item, outgoing.messages[i].bound);
        }
        movesOut = moves;
        pushesOut = pushes;
    }
    static uint64_t ticks() {
#if defined(__x86_64__) || defined(__i386__)
        return __builtin_ia32_rdtsc();
#else
        return uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
    }
    uint64_t drainedByOther() const {
        return other_.published.load(std::memory_order_acquire) & ~kIdle;
    }
    /// Moves held messages into the ring, as far as there is room.
    void sendHeld() {
        if (held_.empty()) return;
        drainedByOther_ = drainedByOther();
        size_t n = 0;
        for (; n < held_.size() && sent_ - drainedByOther_ < SplitShared::kRing; ++n) {
            outbox_[sent_ & (SplitShared::kRing - 1)] = held_[n];
            ++sent_;
        }
        held_.erase(held_.begin(), held_.begin() + std::ptrdiff_t(n));
    }
    void flush() {
        if (sent_ != flushed_) {
            mine_.sent.store(sent_, std::memory_order_release);
            flushed_ = sent_;
        }
    }
    void publish(bool idle) {
        const uint64_t word = (idle ? kIdle : 0) | drained_;
        if (word != published_) {
            mine_.published.store(word, std::memory_order_release);
            published_ = word;
        }
    }
    /// Queues the offers the other half sent. Returns the number of pushes.
    uint32_t drain() {
        const uint64_t available = other_.sent.load(std::memory_order_acquire);
        uint32_t pushes = 0;
        for (; drained_ < available; ++drained_) {
            const SplitMessage m = inbox_[drained_ & (SplitShared::kRing - 1)];
            pushes += offer<Up>(a_, int32_t(m.item), m.bound, m.item, queue_, *this);
        }
        return pushes;
    }

    SplitShared& shared_;
    SplitShared::Side& mine_;
    SplitShared::Side& other_;
    SplitMessage* outbox_;
    const SplitMessage* inbox_;
    const AxisArrays a_;
    detail::RadixQueue& queue_;
    std::vector<SplitMessage> held_;  ///< sent while the ring was full
    uint64_t sent_ = 0, flushed_ = 0, drained_ = 0, drainedByOther_ = 0;
    uint64_t moves_ = 0, pushes_ = 0, busy_ = 0;
    uint64_t published_ = UINT64_MAX;
    uint32_t clock_ = 0;
    uint8_t most_ = 0;
    bool done_ = false;
};

/// How the two threads share a split axis's halves. Each first solves a whole axis of its
/// own; the first to finish steps both halves (the one behind catching up, so none is moved
/// twice for being early), until the second one arrives and takes the upper half. A thread
/// that a busy machine slows, or whose axis had more to do, so costs the other no idle time:
/// where the other two axes ran side by side after the split, the faster thread waited for
/// the slower at the end.
struct SplitTeam {
    std::atomic<int> arrived{0};
    std::atomic<bool> asked{false};   ///< the second thread asks for the upper half
    std::atomic<bool> handed{false};  ///< the first thread stepped it for the last time
};

/// Thread `t`'s share of the split's halves (see SplitTeam).
template <class Half>
void joinSplit(SplitTeam& team, Half& lower, Half& upper, const std::atomic<bool>& failed) {
    uint32_t spins = 0;
    auto relax = [&](bool worked) {
        if (worked) {
            spins = 0;
        } else {
            cpuRelax(spins);
        }
    };
    if (team.arrived.fetch_add(1, std::memory_order_acq_rel) == 0) {
        bool both = true;
        bool lowerDone = false, upperDone = false;
        while (!lowerDone || (both && !upperDone)) {
            if (both && team.asked.load(std::memory_order_acquire)) {
                both = false;
                team.handed.store(true, std::memory_order_release);
            }
            bool worked = false;
            if (!lowerDone) {
                const auto step = lower.step();
                lowerDone = step == Half::Step::kDone;
                worked |= step == Half::Step::kWorked;
            }
            if (both && !upperDone) {
                const auto step = upper.step();
                upperDone = step == Half::Step::kDone;
                worked |= step == Half::Step::kWorked;
            }
            relax(worked);
        }
        // Done before the other thread asked: its steps of the upper half find it done.
        if (both) team.handed.store(true, std::memory_order_release);
        return;
    }
    team.asked.store(true, std::memory_order_release);
    while (!team.handed.load(std::memory_order_acquire)) {
        if (failed.load(std::memory_order_relaxed)) return;
        cpuRelax(spins);
    }
    for (;;) {
        const auto step = upper.step();
        if (step == Half::Step::kDone) break;
        relax(step == Half::Step::kWorked);
    }
}

/// Sends each offer of the sponsors' visit to the queue of the half its element is in (the
/// visit runs on one thread, before the halves start).
struct RoutedQueue {
    const uint8_t* owner;
    std::array<detail::RadixQueue*, 2> queues;
    void push(uint32_t key, uint32_t payload) {
        queues[owner[payload] & kHalfBit]->push(key, payload);
    }
};

/// Work for each of the two threads before they share the split axis (the other axes).
using BeforeSplit = std::function<void()>;

/// Solves one axis with two threads, `owner` naming each element's half, when every sponsor
/// moves the same way `Up` and the sponsors' visits find nothing to push the other way: this
/// thread runs `beforeFirst`, the other `beforeSecond`, then both share the halves (see
/// SplitTeam). Returns false, with only the sponsors moved and neither run, when the visits
/// push the other way, or when no thread can be started. `busy`: each half's batches' time.
template <int Axis, bool Up>
bool solveSplitAxis(const AxisProblem& p, const uint8_t* owner, AxisScratch& scratch,
                    AxisStats& stats, std::array<double, 2>& busy, const BeforeSplit& beforeFirst,
                    const BeforeSplit& beforeSecond) {
    scratch.prepare(p.count, true);
    const AxisArrays a = orderedArrays(p, scratch, owner);
    // The sponsors' visits, as in solveOrdered, on this thread.
    placeSponsors(p, scratch);
    scratch.radix.clear();
    scratch.radix2.clear();
    RoutedQueue routed{owner, {&scratch.radix, &scratch.radix2}};
    WholeAxis whole;
    uint64_t against = 0, pushes = 0;
    for (const uint32_t s : p.sponsors) {
        pushes += queueNeighboursDir<Axis, Up>(a, s, a.x[s], routed, whole);
        against += queueNeighboursDir<Axis, !Up>(a, s, a.x[s], routed, whole);
    }
    auto giveUp = [&] {
        scratch.radix.clear();
        scratch.radix2.clear();
        return false;
    };
    if (against != 0) return giveUp();

    SplitShared shared;
    for (auto& box : shared.outbox) box = std::make_unique<SplitMessage[]>(SplitShared::kRing);
    SplitHalf<Axis, Up> lower(shared, 0, a, scratch.radix);
    SplitHalf<Axis, Up> upper(shared, 1, a, scratch.radix2);
    SplitTeam team;
    std::exception_ptr errorFirst, errorSecond;
    // Two plain threads, not TBB tasks: the halves must run at the same time (a task may wait
    // for a worker).
    auto run = [&](const BeforeSplit& before, std::exception_ptr& error) {
        try {
            before();
            joinSplit(team, lower, upper, shared.failed);
        } catch (...) {
            error = std::current_exception();
            shared.failed.store(true);
        }
    };
    std::thread helper;
    try {
        helper = std::thread(run, std::cref(beforeSecond), std::ref(errorSecond));
    } catch (const std::exception&) {  // no thread (system_error) or no memory for one
        return giveUp();
    }
    run(beforeFirst, errorFirst);
    helper.join();
    if (errorFirst) std::rethrow_exception(errorFirst);
    if (errorSecond) std::rethrow_exception(errorSecond);
    scratch.targetsClean = true;  // both halves ran their queues empty
    const AxisStats statsLower = lower.stats(), statsUpper = upper.stats();
    stats.moves = statsLower.moves + statsUpper.moves;
    stats.pushes = pushes + statsLower.pushes + statsUpper.pushes;
    stats.peakQueue = statsLower.peakQueue + statsUpper.peakQueue;
    stats.maxMovesPerElement =
        std::max(statsLower.maxMovesPerElement, statsUpper.maxMovesPerElement);
    busy = {lower.busy(), upper.busy()};
    return true;
}

/// solveSplitAxis for a run-time axis and direction.
bool solveSplit(int axis, bool up, const AxisProblem& p, const uint8_t* owner, AxisScratch& scratch,
                AxisStats& stats, std::array<double, 2>& busy, const BeforeSplit& beforeFirst,
                const BeforeSplit& beforeSecond) {
    using Fn = bool (*)(const AxisProblem&, const uint8_t*, AxisScratch&, AxisStats&,
                        std::array<double, 2>&, const BeforeSplit&, const BeforeSplit&);
    static constexpr Fn kSolve[3][2] = {{solveSplitAxis<0, false>, solveSplitAxis<0, true>},
                                        {solveSplitAxis<1, false>, solveSplitAxis<1, true>},
                                        {solveSplitAxis<2, false>, solveSplitAxis<2, true>}};
    return kSolve[axis][up ? 1 : 0](p, owner, scratch, stats, busy, beforeFirst, beforeSecond);
}

template <class Queue>
AxisStats solveOrderedAxis(const AxisProblem& p, AxisScratch& scratch, Queue& queue) {
    using Fn = AxisStats (*)(const AxisProblem&, AxisScratch&, Queue&);
    static constexpr Fn kSolve[3][2] = {{solveOrdered<0, false>, solveOrdered<0, true>},
                                        {solveOrdered<1, false>, solveOrdered<1, true>},
                                        {solveOrdered<2, false>, solveOrdered<2, true>}};
    return kSolve[p.axis][p.exactStart ? 1 : 0](p, scratch, queue);
}

/// After a solve from an exact start (AxisProblem::exactStart) without conflicts, every link
/// holds exactly except, possibly, links of held elements: sponsors and pinned ones stay where
/// they are put, so a neighbour that moved away, or another held element, can leave their
/// link outside its limits. Whether those hold too, and so the next solve starts exact.
bool heldLinksHold(const AxisProblem& p) {
    auto holds = [&](uint32_t h) {
        const HalfLimits lh = p.limits[p.material[h]];
        for (int d = 0; d < kDirections; ++d) {
            const int32_t n = p.neighbours[size_t{h} * kDirections + d];
            if (n < 0) continue;
            const HalfLimits ln = p.limits[p.material[n]];
            // h's interval given n, which sits in direction d from h (the solve's own sums).
            const Interval iv = allowed(p.axis, d, p.positions[n], lh.lo + ln.lo, lh.hi + ln.hi,
                                        lh.shear + ln.shear);
            if (!(iv.lo <= p.positions[h] && p.positions[h] <= iv.hi)) return false;
        }
        return true;
    };
    return std::all_of(p.sponsors.begin(), p.sponsors.end(), holds) &&
           std::all_of(p.pinned.begin(), p.pinned.end(), holds);
}

VITREO_KERNEL AxisStats solveClassic(const AxisProblem& p, AxisScratch& scratch) {
    AxisStats stats;
    uint8_t* state = scratch.state.data() + 1;
    uint8_t* dirty = scratch.dirty.data();
    float* x = p.positions;
    const int32_t* nbr = p.neighbours;
    const uint16_t* mat = p.material;
    const HalfLimits* lim = p.limits;
    const float tol = p.tolerance;
    const int axis = p.axis;
    std::vector<uint32_t>& fifo = scratch.fifo;
    fifo.clear();

    // Gibson 1997: sponsors first, then every moved element in the order it moved; an element
    // moved once (or held: its state is not zero) is never examined again.
    for (const uint32_t e : p.pinned) hold(scratch, e);
    for (size_t i = 0; i < p.sponsors.size(); ++i) {
        const uint32_t s = p.sponsors[i];
        x[s] = p.targets[i];
        hold(scratch, s);
        fifo.push_back(s);
    }
    for (size_t head = 0; head < fifo.size(); ++head) {
        const uint32_t e = fifo[head];
        const float xe = x[e];
        const HalfLimits le = lim[mat[e]];
        const int32_t* row = nbr + size_t{e} * kDirections;
        for (int d = 0; d < kDirections; ++d) {
            const int32_t n = row[d];
            if (n < 0 || state[n] != 0) continue;
            const HalfLimits ln = lim[mat[n]];
            const Interval iv =
                allowed(axis, d ^ 1, xe, le.lo + ln.lo, le.hi + ln.hi, le.shear + ln.shear);
            const float xn = x[n];
            if (iv.lo - xn > tol) {
                x[n] = iv.lo;
                state[n] = kUp | 1;
            } else if (xn - iv.hi > tol) {
                x[n] = iv.hi;
                state[n] = kDown | 1;
            } else {
                continue;
            }
            dirty[uint32_t(n) >> kPageShift] = 1;
            ++stats.moves;
            ++stats.pushes;
            fifo.push_back(static_cast<uint32_t>(n));
        }
    }
    stats.peakQueue = fifo.size();
    stats.maxMovesPerElement = stats.moves > 0 ? 1 : 0;
    return stats;
}

}  // namespace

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

size_t AxisScratch::bytesUsed() const {
    return footprint(state) + footprint(target) + dirty.capacity() +
           held.capacity() * sizeof(uint32_t) + radix.bytesUsed() + radix2.bytesUsed() +
           heap.bytesUsed() + fifo.capacity() * sizeof(uint32_t);
}

void AxisScratch::prepare(size_t count, bool targets) {
    const size_t pages = (count + kPageSize - 1) >> kPageShift;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    if (state.size() != count + 1) {
        state.assign(count + 1, 0);
        dirty.assign(pages, 0);
        target.clear();
    } else {
        // A solve that stopped early (an exception, a split given up) left targets anywhere.
        const bool clearTargets = !target.empty() && !targetsClean;
        if (!clearTargets) {
            for (const uint32_t e : held) target[e] = nan;
        }
        for (size_t page = 0; page < pages; ++page) {
            if (!dirty[page]) continue;
            const size_t begin = page << kPageShift, end = std::min(count, begin + kPageSize);
            std::fill(state.begin() + 1 + begin, state.begin() + 1 + end, uint8_t{0});
            if (clearTargets) std::fill(target.begin() + begin, target.begin() + end, nan);
            dirty[page] = 0;
        }
    }
    held.clear();
    targetsClean = false;
    // Classic ChainMail keeps no targets: free them rather than count them.
    if (!targets) {
        target = {};
    } else if (target.size() != count) {
        target.assign(count, nan);
    }
}

AxisStats solveAxis(Order order, const AxisProblem& problem, AxisScratch& scratch) {
    scratch.prepare(problem.count, order != Order::Classic);
    switch (order) {
        case Order::Enhanced:
            return solveOrderedAxis(problem, scratch, scratch.radix);
        case Order::EnhancedHeap:
            return solveOrderedAxis(problem, scratch, scratch.heap);
        case Order::Classic:
            return solveClassic(problem, scratch);
    }
    return {};
}

AxisStats solveAxisTraced(const AxisProblem& problem, AxisScratch& scratch,
                          std::vector<uint64_t>& trace) {
    scratch.prepare(problem.count, true);
    detail::TracingQueue<detail::RadixQueue> queue(scratch.radix, trace);
    return solveOrderedAxis(problem, scratch, queue);
}

size_t ChainMailSolver::scratchBytes() const {
    size_t bytes = 0;
    for (const auto& s : scratch_) bytes += s.bytesUsed();
    // The halves of a split solve: who owns what, and the two message rings while it runs.
    bytes += footprint(owner_) + seen_.capacity() * sizeof(uint64_t);
    if (splitSolves_ > 0) bytes += 2 * SplitShared::kRing * sizeof(SplitMessage);
    return bytes;
}

int ChainMailSolver::splitAxis(const Lattice& lattice, std::span<const uint32_t> ids,
                               const std::array<std::vector<float>, 3>& targets) {
    if (options_.order != Order::Enhanced || lattice.size() < options_.splitMinElements ||
        ids.empty()) {
        return -1;
    }
    const size_t threads = std::min<size_t>(
        tbb::this_task_arena::max_concurrency(),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    if (threads < 2 || threads > 3) return -1;  // from four threads on, each axis has its own
    // The axis with the largest total sponsor displacement has the most to do.
    std::array<double, 3> moved{};
    for (int c = 0; c < 3; ++c) {
        const float* x = lattice.positions(c);
        for (size_t i = 0; i < ids.size(); ++i) moved[c] += std::fabs(targets[c][i] - x[ids[i]]);
    }
    const int axis = int(std::max_element(moved.begin(), moved.end()) - moved.begin());
    if (moved[axis] == 0) return -1;
    // Only a solve whose moves all go one way is independent of order (see offer).
    bool up = false, down = false;
    const float* x = lattice.positions(axis);
    for (size_t i = 0; i < ids.size(); ++i) {
        up |= targets[axis][i] > x[ids[i]];
        down |= targets[axis][i] < x[ids[i]];
    }
    if (up == down) return -1;
    splitUp_ = up;

    // The cut: a plane through the sponsors' median, across the direction in which they
    // spread most (a grabbed face splits into two half faces whose waves run side by side);
    // for a compact sponsor set, across the lattice's longest extent. Whole 8^3 blocks go to
    // one half or the other.
    std::array<std::vector<float>, 3> coords;
    int across = 0;
    float spread = -1;
    for (int c = 0; c < 3; ++c) {
        const float* x = lattice.positions(c);
        coords[c].resize(ids.size());
        for (size_t i = 0; i < ids.size(); ++i) coords[c][i] = x[ids[i]];
        const auto [lo, hi] = std::minmax_element(coords[c].begin(), coords[c].end());
        if (*hi - *lo > spread) spread = *hi - *lo, across = c;
    }
    // The blocks' extent: lo = the lowest origin, hi = the highest origin + 8.
    std::array<int, 3> lo{INT32_MAX, INT32_MAX, INT32_MAX}, hi{INT32_MIN, INT32_MIN, INT32_MIN};
    for (const VoxelBlock& b : lattice.blocks()) {
        for (int c = 0; c < 3; ++c)
            lo[c] = std::min(lo[c], b.origin[c]), hi[c] = std::max(hi[c], b.origin[c] + 8);
    }
    if (spread < 8) {
        for (int c = 0; c < 3; ++c) {
            if (hi[c] - lo[c] > hi[across] - lo[across]) across = c;
        }
    }
    std::vector<float>& along = coords[across];
    std::nth_element(along.begin(), along.begin() + along.size() / 2, along.end());
    const int median = int(std::lround(along[along.size() / 2] / 8.0f)) * 8;

    // The owner bytes follow from the rest coordinates alone (face links join rest neighbours),
    // so they are kept while the blocks, the axis and the cut stay. An edge bit must never be
    // missing (an interior visit would write the other half's elements), hence the blocks'
    // fingerprint in the key and not just the lattice's size.
    uint64_t blocksHash = 1469598103934665603ull;
    auto mix = [&blocksHash](uint64_t v) { blocksHash = (blocksHash ^ v) * 1099511628211ull; };
    for (const VoxelBlock& b : lattice.blocks()) {
        for (int c = 0; c < 3; ++c) mix(uint32_t(b.origin[c]));
        for (const uint64_t word : b.mask) mix(word);
    }
    // The cut: the median shifted by the layers the last splits' timings moved it (see
    // cutShiftWanted), each half keeping a layer of blocks.
    const std::array<int64_t, 4> key{int64_t(lattice.size()), across, median, int64_t(blocksHash)};
    if (key != ownerKey_ || owner_.size() != lattice.size()) {
        ownerKey_ = key;
        splitShift_ = 0;
        splitLean_ = 0;
        ownerCut_ = INT32_MIN;  // every block to be computed
    }
    int cut = median + 8 * splitShift_;
    if (hi[across] - lo[across] >= 16) cut = std::clamp(cut, lo[across] + 8, hi[across] - 8);
    splitShift_ = (cut - median) / 8;
    splitLayers_ = {(cut - lo[across]) / 8, (hi[across] - cut) / 8};
    if (cut != ownerCut_) {
        // Only the blocks next to the old or the new cut change.
        const bool all = ownerCut_ == INT32_MIN;
        if (all) owner_.assign(lattice.size(), 0);
        const int from = all ? INT32_MIN : std::min(cut, ownerCut_) - 8;
        const int to = all ? INT32_MAX : std::max(cut, ownerCut_);
        const std::vector<VoxelBlock>& blocks = lattice.blocks();
        for (size_t b = 0; b < blocks.size(); ++b) {
            const int o = blocks[b].origin[across];
            if (o < from || o > to) continue;
            lattice.forEachInBlock(b, [&](size_t e, const Coord3& ijk) {
                const int c = ijk[across];
                owner_[e] = (c >= cut ? kHalfBit : 0) | (c == cut - 1 || c == cut ? kEdgeBit : 0);
            });
        }
        ownerCut_ = cut;
    }
    return axis;
}

SolveStats ChainMailSolver::solve(Lattice& lattice, std::span<const Sponsor> sponsors) {
    if (lattice.empty()) throw ValueError("solve: the lattice has no elements");
    if (!(options_.tolerance >= 0.0f) || !std::isfinite(options_.tolerance)) {
        throw ValueError("solve: tolerance must be finite and >= 0");
    }
    // Validate everything before touching the lattice. Duplicates are found with one bit per
    // element, kept between solves and cleared again word by word (a hash set of a face's 16 K
    // sponsors, and a string stream per sponsor, cost more than a whole solve's bookkeeping).
    {
        seen_.resize((lattice.size() + 63) / 64);
        // However the loop ends (a throw included), the words it marked are zero again after it.
        struct Unmark {
            std::vector<uint64_t>& seen;
            std::span<const Sponsor> marked;
            ~Unmark() {
                for (const Sponsor& s : marked) seen[s.element >> 6] = 0;
            }
        } unmark{seen_, sponsors.first(0)};
        for (size_t i = 0; i < sponsors.size(); ++i) {
            const Sponsor& s = sponsors[i];
            if (s.element >= lattice.size()) {
                std::ostringstream msg;
                msg << "solve: sponsor " << i << " names element " << s.element << " of "
                    << lattice.size();
                throw ValueError(msg.str());
            }
            if (lattice.removed(s.element)) {
                std::ostringstream msg;
                msg << "solve: sponsor " << i << " names removed element " << s.element;
                throw ValueError(msg.str());
            }
            if (!(std::isfinite(s.target[0]) && std::isfinite(s.target[1]) &&
                  std::isfinite(s.target[2]))) {
                std::ostringstream msg;
                msg << "solve: sponsor " << i << " (element " << s.element
                    << ") has a non-finite target (" << s.target[0] << ", " << s.target[1] << ", "
                    << s.target[2] << ")";
                throw ValueError(msg.str());
            }
            uint64_t& word = seen_[s.element >> 6];
            const uint64_t bit = uint64_t{1} << (s.element & 63);
            if (word & bit) {
                size_t first = 0;
                while (sponsors[first].element != s.element) ++first;
                std::ostringstream msg;
                msg << "solve: element " << s.element << " is sponsor " << first << " and " << i;
                throw ValueError(msg.str());
            }
            word |= bit;
            unmark.marked = sponsors.first(i + 1);
        }
    }  // the marks are cleared here

    const float step = solveGrid(lattice, sponsors);
    std::vector<uint32_t> ids(sponsors.size());
    std::array<std::vector<float>, 3> targets;
    for (size_t i = 0; i < sponsors.size(); ++i) ids[i] = sponsors[i].element;
    for (int c = 0; c < 3; ++c) {
        targets[c].resize(sponsors.size());
        for (size_t i = 0; i < sponsors.size(); ++i) {
            targets[c][i] = std::nearbyint(sponsors[i].target[c] / step) * step;
        }
    }
    // Read before makeProblem() takes write access to the positions, which forgets it. Classic
    // ChainMail has no use for it, and leaves violated links: nothing exact after it.
    std::array<bool, 3> exact{};
    for (int c = 0; c < 3; ++c) {
        exact[c] = options_.order != Order::Classic && step <= lattice.exactGrid(c) &&
                   step > options_.tolerance;
    }
    std::array<std::vector<HalfLimits>, 3> limits;
    std::array<AxisStats, 3> axisStats;
    auto makeProblem = [&](int c) {
        limits[c] = halfLimitsForAxis(lattice.materials(), c);
        for (HalfLimits& l : limits[c]) l = onGrid(l, step);
        AxisProblem p;
        p.axis = c;
        p.count = lattice.size();
        p.neighbours = lattice.neighbours();
        p.material = lattice.materialIndices();
        p.limits = limits[c].data();
        p.pinned = lattice.pinnedElements();
        p.positions = lattice.positions(c);
        p.sponsors = ids;
        p.targets = targets[c];
        p.tolerance = options_.tolerance;
        p.exactStart = exact[c];
        p.loosest = limits[c].front();
        for (const HalfLimits& l : limits[c]) {
            p.loosest.lo = std::max(p.loosest.lo, l.lo);
            p.loosest.hi = std::min(p.loosest.hi, l.hi);
            p.loosest.shear = std::min(p.loosest.shear, l.shear);
        }
        return p;
    };
    // Made once, before any thread starts (making one takes write access to the lattice's
    // positions), and read again by heldLinksHold at the end, limits and all.
    const std::array<AxisProblem, 3> problems = {makeProblem(0), makeProblem(1), makeProblem(2)};
    auto runAxis = [&](int c) {
        axisStats[c] = solveAxis(options_.order, problems[c], scratch_[c]);
    };

    const int split = options_.parallelAxes ? splitAxis(lattice, ids, targets) : -1;
    if (split >= 0) {
        // Two threads: the other two axes side by side, then the axis with the most to do
        // split between them (three equal axes on two cores would otherwise leave one idle a
        // third of the time); the first to finish starts the split alone (see SplitTeam).
        const AxisProblem& p = problems[split];
        const int a = split == 0 ? 1 : 0, b = split == 2 ? 1 : 2;
        const AxisProblem &pa = problems[a], &pb = problems[b];
        const BeforeSplit first = [&] {
            axisStats[a] = solveAxis(options_.order, pa, scratch_[a]);
        };
        const BeforeSplit second = [&] {
            axisStats[b] = solveAxis(options_.order, pb, scratch_[b]);
        };
        ++splitSolves_;
        std::array<double, 2> busy{};
        if (solveSplit(split, splitUp_, p, owner_.data(), scratch_[split], axisStats[split], busy,
                       first, second)) {
            // Moved when two splits in a row ask for it: one solve's timings on a shared
            // machine are noisy, and each move rewrites the owner bytes of three layers. The
            // halves' times follow their elements' costs and the speed of the core that ran
            // them: mostly the second thread to arrive runs the upper half.
            const int want = detail::cutShiftWanted(busy, splitLayers_);
            if (want != 0 && want == splitLean_) {
                splitShift_ += want;
                splitLean_ = 0;
            } else {
                splitLean_ = want;
            }
        } else {
            ++splitRetries_;
            runAxis(split);
            tbb::parallel_invoke(first, second);
        }
    } else if (options_.parallelAxes) {
        tbb::parallel_invoke([&] { runAxis(0); }, [&] { runAxis(1); }, [&] { runAxis(2); });
    } else {
        for (int c = 0; c < 3; ++c) runAxis(c);
    }

    // An exact start without conflicts ends exact on this grid (every move goes to a bound of
    // its sponsor's link, a grid point, and Dijkstra leaves no link violated) unless a held
    // element keeps a link outside its limits (see heldLinksHold).
    for (int c = 0; c < 3; ++c) {
        const bool stays = exact[c] && axisStats[c].conflicts == 0 && heldLinksHold(problems[c]);
        lattice.setExactGrid(c, stays ? step : 0.0f);
    }

    SolveStats stats;
    stats.exactStart = exact;
    for (int c = 0; c < 3; ++c) {
        stats.moves[c] = axisStats[c].moves;
        stats.pushes[c] = axisStats[c].pushes;
        stats.conflicts[c] = axisStats[c].conflicts;
        stats.peakQueue[c] = axisStats[c].peakQueue;
        stats.maxMovesPerElement[c] = axisStats[c].maxMovesPerElement;
    }
    // Elements moved on any axis. When one axis alone moved anything, each element at most
    // once, they are its moves: no need to read a move count per element (measured: the
    // reading was 1.4 % of a profile's samples of vitreo_bench_core enhanced, whose solves
    // each move along one axis; 0.15 % without it).
    int movingAxes = 0, moving = 0;
    for (int c = 0; c < 3; ++c) {
        if (axisStats[c].moves > 0) {
            ++movingAxes;
            moving = c;
        }
    }
    if (movingAxes == 0) return stats;
    if (movingAxes == 1 && axisStats[moving].maxMovesPerElement <= 1) {
        stats.elementsTouched = axisStats[moving].moves;
        return stats;
    }
    // Otherwise from the pages some axis touched (the move counts stay in the scratch until
    // the next solve's prepare()). A page no axis touched holds zeros: only the axes that
    // touched a page are read.
    const size_t count = lattice.size();
    for (size_t page = 0; page < scratch_[0].dirty.size(); ++page) {
        std::array<const uint8_t*, 3> touched;
        int axes = 0;
        for (const AxisScratch& s : scratch_) {
            if (s.dirty[page]) touched[axes++] = s.state.data() + 1;
        }
        if (axes == 0) continue;
        for (int i = axes; i < 3; ++i) touched[i] = touched[0];
        const size_t begin = page << kPageShift;
        const size_t end = std::min(count, begin + AxisScratch::kPageSize);
        uint64_t moved = 0;
        for (size_t e = begin; e < end; ++e) {
            moved += ((touched[0][e] | touched[1][e] | touched[2][e]) & kCountMask) != 0;
        }
        stats.elementsTouched += moved;
    }
    return stats;
}

namespace detail {

int cutShiftWanted(const std::array<double, 2>& busy, const std::array<int, 2>& layers) {
    // A layer costs about its half's busy time over the half's layers. Moving one narrows the
    // gap only when the gap is larger than that layer's cost; otherwise the cut would swing
    // back and forth.
    const double gap = busy[0] - busy[1];
    if (layers[0] > 1 && gap > busy[0] / layers[0]) return -1;
    if (layers[1] > 1 && -gap > busy[1] / layers[1]) return 1;
    return 0;
}

}  // namespace detail

SolveStats solve(Lattice& lattice, std::span<const Sponsor> sponsors, const SolveOptions& options) {
    ChainMailSolver solver(options);
    return solver.solve(lattice, sponsors);
}

LinkCheck checkLinks(const Lattice& lattice, float tolerance) {
    LinkCheck check;
    for (int c = 0; c < 3; ++c) {
        const std::vector<HalfLimits> lim = halfLimitsForAxis(lattice.materials(), c);
        const float* x = lattice.positions(c);
        const uint16_t* mat = lattice.materialIndices();
        for (size_t e = 0; e < lattice.size(); ++e) {
            for (int d = 0; d < kDirections; d += 2) {  // each link once, from its -side
                const int32_t n = lattice.neighbour(e, d);
                if (n < 0) continue;
                const HalfLimits a = lim[mat[e]];
                const HalfLimits b = lim[mat[n]];
                // n is in direction d from e; e's allowed interval w.r.t. n:
                const Interval iv =
                    allowed(c, d, x[n], a.lo + b.lo, a.hi + b.hi, a.shear + b.shear);
                const float excess = std::max(iv.lo - x[e], x[e] - iv.hi);
                ++check.links;
                if (excess > tolerance) ++check.violated;
                check.maxExcess = std::max(check.maxExcess, excess);
            }
        }
    }
    return check;
}

}  // namespace vitreo::core
