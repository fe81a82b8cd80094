// The driver of a ChainMail solve (ChainMailSolver::solve): checks the input, snaps the
// sponsors' targets to the solve's grid (core/SolveGrid.cpp), sets up one AxisProblem per
// axis and solves the three axes (in turn, side by side, or with the busiest one split
// between two threads: core/SplitSolve.cpp), then records which axes stay exact and counts
// the elements moved.
#include "core/ChainMail.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "core/Error.h"
#include "core/impl/LinkCheck.h"
#include "core/impl/SolveState.h"
#include "core/impl/SplitCut.h"
#include "core/impl/SplitSolve.h"

namespace vitreo::core {

using namespace impl;

namespace {

/// The sponsors as the axis kernels take them: their elements, and per axis their targets
/// snapped to the solve's grid.
struct GridSponsors {
    std::vector<uint32_t> ids;
    std::array<std::vector<float>, 3> targets;
};

GridSponsors snapToGrid(std::span<const Sponsor> sponsors, float step) {
    GridSponsors s;
    s.ids.resize(sponsors.size());
    for (size_t i = 0; i < sponsors.size(); ++i) s.ids[i] = sponsors[i].element;
    for (int c = 0; c < 3; ++c) {
        s.targets[c].resize(sponsors.size());
        for (size_t i = 0; i < sponsors.size(); ++i) {
            s.targets[c][i] = std::nearbyint(sponsors[i].target[c] / step) * step;
        }
    }
    return s;
}

/// Axis c of the solve. `limits` receives the axis's half limits on the grid, which the
/// problem points into. Takes write access to the lattice's positions (which forgets its
/// exact grid: read that before).
AxisProblem axisProblem(Lattice& lattice, int c, float step, const GridSponsors& sponsors,
                        float tolerance, bool exact, std::vector<HalfLimits>& limits) {
    limits = halfLimitsForAxis(lattice.materials(), c);
    for (HalfLimits& l : limits) l = onGrid(l, step);
    AxisProblem p;
    p.axis = c;
    p.count = lattice.size();
    p.neighbours = lattice.neighbours();
    p.material = lattice.materialIndices();
    p.limits = limits.data();
    p.pinned = lattice.pinnedElements();
    p.positions = lattice.positions(c);
    p.sponsors = sponsors.ids;
    p.targets = sponsors.targets[c];
    p.tolerance = tolerance;
    p.exactStart = exact;
    p.loosest = limits.front();
    for (const HalfLimits& l : limits) {
        p.loosest.lo = std::max(p.loosest.lo, l.lo);
        p.loosest.hi = std::min(p.loosest.hi, l.hi);
        p.loosest.shear = std::min(p.loosest.shear, l.shear);
    }
    return p;
}

/// Elements moved on any axis, sponsors excluded.
uint64_t elementsTouched(const std::array<AxisStats, 3>& axisStats,
                         const std::array<AxisScratch, 3>& scratch, size_t count) {
    // When one axis alone moved anything, each element at most once, they are its moves, and
    // no move count needs to be read.
    int movingAxes = 0, moving = 0;
    for (int c = 0; c < 3; ++c) {
        if (axisStats[c].moves > 0) {
            ++movingAxes;
            moving = c;
        }
    }
    if (movingAxes == 0) return 0;
    if (movingAxes == 1 && axisStats[moving].maxMovesPerElement <= 1) {
        return axisStats[moving].moves;
    }
    // Otherwise from the pages some axis touched (the move counts stay in the scratch until
    // the next solve's prepare()). A page no axis touched holds zeros: only the axes that
    // touched a page are read.
    uint64_t touched = 0;
    for (size_t page = 0; page < scratch[0].dirty.size(); ++page) {
        std::array<const uint8_t*, 3> states;
        int axes = 0;
        for (const AxisScratch& s : scratch) {
            if (s.dirty[page]) states[axes++] = s.state.data() + 1;
        }
        if (axes == 0) continue;
        for (int i = axes; i < 3; ++i) states[i] = states[0];
        const size_t begin = page << kPageShift;
        const size_t end = std::min(count, begin + AxisScratch::kPageSize);
        uint64_t moved = 0;
        for (size_t e = begin; e < end; ++e) {
            moved += ((states[0][e] | states[1][e] | states[2][e]) & kCountMask) != 0;
        }
        touched += moved;
    }
    return touched;
}

}  // namespace

void ChainMailSolver::checkInput(const Lattice& lattice, std::span<const Sponsor> sponsors) {
    if (lattice.empty()) throw ValueError("solve: the lattice has no elements");
    if (!(options_.tolerance >= 0.0f) || !std::isfinite(options_.tolerance)) {
        throw ValueError("solve: tolerance must be finite and >= 0");
    }
    // Duplicates are found with one bit per element, kept between solves and cleared again
    // word by word (a hash set of a face's 16 K sponsors, and a string stream per sponsor,
    // cost more than a whole solve's bookkeeping).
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
}

void ChainMailSolver::solveWithSplit(int split, const std::array<AxisProblem, 3>& problems,
                                     std::array<AxisStats, 3>& axisStats) {
    // Two threads: the other two axes side by side, then the axis with the most to do split
    // between them (three equal axes on two cores would otherwise leave one idle a third of
    // the time); the first to finish starts the split alone (see SplitTeam).
    const AxisProblem& p = problems[split];
    const int a = split == 0 ? 1 : 0, b = split == 2 ? 1 : 2;
    const AxisProblem &pa = problems[a], &pb = problems[b];
    const BeforeSplit first = [&] { axisStats[a] = solveAxis(options_.order, pa, scratch_[a]); };
    const BeforeSplit second = [&] { axisStats[b] = solveAxis(options_.order, pb, scratch_[b]); };
    ++splitSolves_;
    std::array<double, 2> busy{};
    if (solveSplit(split, splitUp_, p, owner_.data(), scratch_[split], axisStats[split], busy,
                   first, second)) {
        // Moved when two splits in a row ask for it: one solve's timings are noisy
        // (other processes share the cores), and each move rewrites the owner bytes of three
        // layers. The halves' times follow their elements' costs and the speed of the core that ran
        // them: mostly the second thread to arrive runs the upper half.
        const int want = cutShiftWanted(busy, splitLayers_);
        if (want != 0 && want == splitLean_) {
            splitShift_ += want;
            splitLean_ = 0;
        } else {
            splitLean_ = want;
        }
    } else {
        ++splitRetries_;
        axisStats[split] = solveAxis(options_.order, p, scratch_[split]);
        tbb::parallel_invoke(first, second);
    }
}

void ChainMailSolver::solveAxes(const Lattice& lattice, const std::array<AxisProblem, 3>& problems,
                                std::span<const uint32_t> ids,
                                const std::array<std::vector<float>, 3>& targets,
                                std::array<AxisStats, 3>& axisStats) {
    auto runAxis = [&](int c) {
        axisStats[c] = solveAxis(options_.order, problems[c], scratch_[c]);
    };
    const int split = options_.parallelAxes ? splitAxis(lattice, ids, targets) : -1;
    if (split >= 0) {
        solveWithSplit(split, problems, axisStats);
    } else if (options_.parallelAxes) {
        tbb::parallel_invoke([&] { runAxis(0); }, [&] { runAxis(1); }, [&] { runAxis(2); });
    } else {
        for (int c = 0; c < 3; ++c) runAxis(c);
    }
}

SolveStats ChainMailSolver::solve(Lattice& lattice, std::span<const Sponsor> sponsors) {
    // Everything is validated before the lattice is touched.
    checkInput(lattice, sponsors);
    const float step = solveGrid(lattice, sponsors);
    const GridSponsors grid = snapToGrid(sponsors, step);
    // Read before axisProblem() takes write access to the positions, which forgets it. Classic
    // ChainMail has no use for it, and leaves violated links: nothing exact after it.
    std::array<bool, 3> exact{};
    for (int c = 0; c < 3; ++c) {
        exact[c] = options_.order != Order::Classic && step <= lattice.exactGrid(c) &&
                   step > options_.tolerance;
    }
    // Made once, before any thread starts (making one takes write access to the lattice's
    // positions), and read again by heldLinksHold at the end, limits and all.
    std::array<std::vector<HalfLimits>, 3> limits;
    std::array<AxisProblem, 3> problems;
    for (int c = 0; c < 3; ++c) {
        problems[c] = axisProblem(lattice, c, step, grid, options_.tolerance, exact[c], limits[c]);
    }
    std::array<AxisStats, 3> axisStats;
    solveAxes(lattice, problems, grid.ids, grid.targets, axisStats);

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
    stats.elementsTouched = elementsTouched(axisStats, scratch_, lattice.size());
    return stats;
}

size_t ChainMailSolver::scratchBytes() const {
    size_t bytes = 0;
    for (const auto& s : scratch_) bytes += s.bytesUsed();
    // The halves of a split solve: who owns what, and the two message rings while it runs.
    bytes += footprint(owner_) + seen_.capacity() * sizeof(uint64_t);
    if (splitSolves_ > 0) bytes += splitRingBytes();
    return bytes;
}

SolveStats solve(Lattice& lattice, std::span<const Sponsor> sponsors, const SolveOptions& options) {
    ChainMailSolver solver(options);
    return solver.solve(lattice, sponsors);
}

}  // namespace vitreo::core
