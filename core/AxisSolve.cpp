// The per-axis kernels of ChainMail: Enhanced ChainMail's largest violation first (Schill,
// Gibson, Bender, Maenner), with the radix queue or the binary heap, and Gibson's 1997
// first-moved-first-processed order (Classic), each for one axis of a solve on plain arrays
// (AxisProblem). The steps the ordered kernel shares with the split solve are inlined from
// core/impl/AxisVisit.h; each kernel is compiled twice (core/KernelTarget.h).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "core/ChainMail.h"
#include "core/KernelTarget.h"
#include "core/RadixQueue.h"
#include "core/impl/AxisVisit.h"
#include "core/impl/LinkCheck.h"
#include "core/impl/SolveState.h"

namespace vitreo::core {

using namespace impl;

namespace {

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

template <class Queue>
AxisStats solveOrderedAxis(const AxisProblem& p, AxisScratch& scratch, Queue& queue) {
    using Fn = AxisStats (*)(const AxisProblem&, AxisScratch&, Queue&);
    static constexpr Fn kSolve[3][2] = {{solveOrdered<0, false>, solveOrdered<0, true>},
                                        {solveOrdered<1, false>, solveOrdered<1, true>},
                                        {solveOrdered<2, false>, solveOrdered<2, true>}};
    return kSolve[p.axis][p.exactStart ? 1 : 0](p, scratch, queue);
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

}  // namespace vitreo::core
