#include "core/ChainMail.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "core/Error.h"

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

// Queue payload: the element index (< Lattice::kMaxElements = 2^29) and, in the top 3 bits,
// the direction of the neighbour (its sponsor) whose link set the element's target. Moving
// to that link's bound cannot violate it from the other side: when e moves up to the lower
// bound x_s + lo given sponsor s, the lower bound e then imposes on s is x_s + lo - hi <= x_s
// (shear: x_s - 2 sh), so the sponsor is not examined again. The item popped for an element
// is always the one that set its current target: a target is replaced only by a strictly
// larger violation, whose key is strictly smaller (or, raised to the floor, pushed later and
// so popped first among equal keys), and the older item is skipped when it comes out. That
// holds until the element's first move: items left from before it could come out after a
// later re-queue set a new target, so later moves examine all six neighbours.
constexpr int kFromShift = 29;
constexpr uint32_t kIndexMask = (uint32_t{1} << kFromShift) - 1;
constexpr int kNoSponsor = 7;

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
};

/// Held elements (sponsors and pinned ones) carry the state bit kSponsorBit and, in the
/// ordered solves, the tentative target +inf: every candidate then fails the lazy
/// decrease-key test |target - x| >= v, so the neighbour visit needs no separate test (nor the
/// state byte).
void hold(AxisScratch& scratch, uint32_t e) {
    scratch.state[e] |= kSponsorBit;
    if (!scratch.target.empty()) scratch.target[e] = std::numeric_limits<float>::infinity();
    scratch.dirty[e >> kPageShift] = 1;
}

/// Examines the neighbours of element e, just moved to xe, and queues every one whose link to
/// e is violated, with the target that satisfies that link. Returns the number of pushes.
///
/// Lazy decrease-key: a neighbour already queued keeps its target unless e violates it more
/// (then the target is replaced and a second item queued; the first is skipped when popped
/// because its element has moved by then or carries the newer target).
template <int Axis, bool Up, class Queue>
[[gnu::always_inline]] inline uint32_t queueNeighboursDir(const AxisArrays a, uint32_t e, float xe,
                                                          int from, Queue& queue) {
    const HalfLimits le = a.lim[a.mat[e]];
    const int32_t* row = a.nbr + size_t{e} * kDirections;
    uint32_t pushes = 0;
#pragma GCC unroll 6
    for (int d = 0; d < kDirections; ++d) {
        // The sponsor e moved to satisfy cannot be violated by that move (see kFromShift).
        if (d == from) continue;
        const int32_t n = row[d];
        if (n < 0) continue;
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
        const float xn = a.x[n];
        const float v = Up ? bound - xn : xn - bound;
        if (v <= a.tol) continue;
        // NaN (nothing queued) compares false: the candidate is taken; +inf (held) rejects it.
        if (std::fabs(a.target[n] - xn) >= v) continue;
        a.target[n] = bound;
        a.dirty[uint32_t(n) >> kPageShift] = 1;
        queue.push(keyOf(v), static_cast<uint32_t>(n) | (uint32_t(d ^ 1) << kFromShift));
        // Its row is read when it comes out, a wave front later: start the fetch now.
        __builtin_prefetch(a.nbr + size_t(n) * kDirections, 0, 1);
        ++pushes;
    }
    return pushes;
}

/// `from`: the direction of e's sponsor, skipped; kNoSponsor checks all six neighbours.
template <int Axis, class Queue>
[[gnu::always_inline]] inline uint32_t queueNeighbours(const AxisArrays a, uint32_t e, float xe,
                                                       bool up, int from, Queue& queue) {
    return up ? queueNeighboursDir<Axis, true>(a, e, xe, from, queue)
              : queueNeighboursDir<Axis, false>(a, e, xe, from, queue);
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
/// sponsor at pop time; the queue payload is the element index and its sponsor's direction.
template <int Axis, class Queue>
AxisStats solveOrdered(const AxisProblem& p, AxisScratch& scratch, Queue& queue) {
    const AxisArrays a{scratch.state.data(),
                       p.positions,
                       scratch.target.data(),
                       scratch.dirty.data(),
                       p.neighbours,
                       p.material,
                       p.limits,
                       p.tolerance};
    queue.clear();
    for (const uint32_t e : p.pinned) hold(scratch, e);
    uint64_t pushes = 0, moves = 0, conflicts = 0;
    size_t peak = 0;
    uint8_t most = 0;

    // A sponsor can move either way; both of its bounds are checked.
    for (size_t i = 0; i < p.sponsors.size(); ++i) {
        const uint32_t s = p.sponsors[i];
        a.x[s] = p.targets[i];
        hold(scratch, s);
    }
    for (const uint32_t s : p.sponsors) {
        pushes += queueNeighbours<Axis>(a, s, a.x[s], true, kNoSponsor, queue);
        pushes += queueNeighbours<Axis>(a, s, a.x[s], false, kNoSponsor, queue);
    }

    const float nan = std::numeric_limits<float>::quiet_NaN();
    while (!queue.empty()) {
        peak = std::max(peak, queue.size());
        const uint32_t item = static_cast<uint32_t>(queue.pop());
        const uint32_t e = item & kIndexMask;
        // The pop order is known a few items ahead: fetch their rows while this one works.
        if (uint32_t f = queue.upcoming(kPrefetchAhead); f != UINT32_MAX) {
            f &= kIndexMask;
            // A 24-byte row can straddle two cache lines.
            __builtin_prefetch(a.nbr + size_t{f} * kDirections);
            __builtin_prefetch(a.nbr + size_t{f} * kDirections + kDirections - 1);
            __builtin_prefetch(a.x + f);
            __builtin_prefetch(a.target + f);
            __builtin_prefetch(a.mat + f);
            __builtin_prefetch(a.state + f);
        }
        const float t = a.target[e];
        if (std::isnan(t)) continue;  // superseded item of an element already moved
        a.target[e] = nan;
        uint8_t st = a.state[e];
        const uint8_t dir = t > a.x[e] ? kUp : kDown;
        if (st & (dir ^ (kUp | kDown))) {
            // Never pull back an element another sponsor moved the other way (the sponsors'
            // targets conflict; the violated link is left for checkLinks to report).
            ++conflicts;
            continue;
        }
        a.x[e] = t;
        st |= dir;
        if ((st & kCountMask) != kCountMask) ++st;
        a.state[e] = st;
        most = std::max<uint8_t>(most, st & kCountMask);
        ++moves;
        // The item's sponsor direction is that of the current target only before e's first
        // move (afterwards an older item can come out after a newer target was set).
        const int from = (st & kCountMask) == 1 ? int(item >> kFromShift) : kNoSponsor;
        pushes += queueNeighbours<Axis>(a, e, t, dir == kUp, from, queue);
    }
    AxisStats stats;
    stats.moves = moves;
    stats.pushes = pushes;
    stats.conflicts = conflicts;
    stats.peakQueue = peak;
    stats.maxMovesPerElement = most;
    return stats;
}

template <class Queue>
AxisStats solveOrderedAxis(const AxisProblem& p, AxisScratch& scratch, Queue& queue) {
    switch (p.axis) {
        case 0:
            return solveOrdered<0>(p, scratch, queue);
        case 1:
            return solveOrdered<1>(p, scratch, queue);
        default:
            return solveOrdered<2>(p, scratch, queue);
    }
}

AxisStats solveClassic(const AxisProblem& p, AxisScratch& scratch) {
    AxisStats stats;
    uint8_t* state = scratch.state.data();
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
    return state.capacity() + target.capacity() * sizeof(float) + dirty.capacity() +
           radix.bytesUsed() + heap.bytesUsed() + fifo.capacity() * sizeof(uint32_t);
}

void AxisScratch::prepare(size_t count, bool targets) {
    const size_t pages = (count + kPageSize - 1) >> kPageShift;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    if (state.size() != count) {
        state.assign(count, 0);
        dirty.assign(pages, 0);
        target.clear();
    } else {
        for (size_t page = 0; page < pages; ++page) {
            if (!dirty[page]) continue;
            const size_t begin = page << kPageShift, end = std::min(count, begin + kPageSize);
            std::fill(state.begin() + begin, state.begin() + end, uint8_t{0});
            if (!target.empty()) std::fill(target.begin() + begin, target.begin() + end, nan);
            dirty[page] = 0;
        }
    }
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
    return bytes;
}

SolveStats ChainMailSolver::solve(Lattice& lattice, std::span<const Sponsor> sponsors) {
    if (lattice.empty()) throw ValueError("solve: the lattice has no elements");
    if (!(options_.tolerance >= 0.0f) || !std::isfinite(options_.tolerance)) {
        throw ValueError("solve: tolerance must be finite and >= 0");
    }
    // Validate everything before touching the lattice.
    std::unordered_map<uint32_t, size_t> seen;
    seen.reserve(sponsors.size());
    for (size_t i = 0; i < sponsors.size(); ++i) {
        const Sponsor& s = sponsors[i];
        std::ostringstream msg;
        if (s.element >= lattice.size()) {
            msg << "solve: sponsor " << i << " names element " << s.element << " of "
                << lattice.size();
            throw ValueError(msg.str());
        }
        if (lattice.removed(s.element)) {
            msg << "solve: sponsor " << i << " names removed element " << s.element;
            throw ValueError(msg.str());
        }
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(s.target[c])) {
                msg << "solve: sponsor " << i << " (element " << s.element
                    << ") has a non-finite target (" << s.target[0] << ", " << s.target[1] << ", "
                    << s.target[2] << ")";
                throw ValueError(msg.str());
            }
        }
        if (!seen.emplace(s.element, i).second) {
            msg << "solve: element " << s.element << " is sponsor " << seen[s.element] << " and "
                << i;
            throw ValueError(msg.str());
        }
    }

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
    std::array<std::vector<HalfLimits>, 3> limits;
    std::array<AxisStats, 3> axisStats;
    auto runAxis = [&](int c) {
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
        axisStats[c] = solveAxis(options_.order, p, scratch_[c]);
    };
    if (options_.parallelAxes) {
        tbb::parallel_invoke([&] { runAxis(0); }, [&] { runAxis(1); }, [&] { runAxis(2); });
    } else {
        for (int c = 0; c < 3; ++c) runAxis(c);
    }

    SolveStats stats;
    for (int c = 0; c < 3; ++c) {
        stats.moves[c] = axisStats[c].moves;
        stats.pushes[c] = axisStats[c].pushes;
        stats.conflicts[c] = axisStats[c].conflicts;
        stats.peakQueue[c] = axisStats[c].peakQueue;
        stats.maxMovesPerElement[c] = axisStats[c].maxMovesPerElement;
    }
    // Elements moved on any axis, from the pages some axis touched (the move counts stay in
    // the scratch until the next solve's prepare()).
    const uint8_t* s0 = scratch_[0].state.data();
    const uint8_t* s1 = scratch_[1].state.data();
    const uint8_t* s2 = scratch_[2].state.data();
    const size_t count = lattice.size();
    for (size_t page = 0; page < scratch_[0].dirty.size(); ++page) {
        if (!(scratch_[0].dirty[page] | scratch_[1].dirty[page] | scratch_[2].dirty[page])) {
            continue;
        }
        const size_t end = std::min(count, (page + 1) << kPageShift);
        for (size_t e = page << kPageShift; e < end; ++e) {
            stats.elementsTouched += ((s0[e] | s1[e] | s2[e]) & kCountMask) != 0;
        }
    }
    return stats;
}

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
