#include "core/Relaxation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/Error.h"

namespace vitreo::core {

namespace {

/// How far offset o = x(n) - x(e) lies outside the equilibrium interval of the link between
/// e and its neighbour n in direction d (positive: o too large, e should move up).
inline float excess(int axis, int d, float o, const HalfLimits& a, const HalfLimits& b) {
    float lo, hi;
    if ((d >> 1) == axis) {
        const float eqLo = a.lo + b.lo;
        const float eqHi = a.hi + b.hi;
        if (d & 1) {  // n is the -axis neighbour: x(e) - x(n) in [eqLo, eqHi]
            lo = -eqHi;
            hi = -eqLo;
        } else {
            lo = eqLo;
            hi = eqHi;
        }
    } else {
        hi = a.shear + b.shear;
        lo = -hi;
    }
    return o > hi ? o - hi : (o < lo ? o - lo : 0.0f);
}

constexpr size_t kGrain = 4096;

// Violations of hard limits below this (voxels) count as none, as in the solver's tests.
constexpr float kHardTolerance = 1e-5f;

}  // namespace

namespace {

// Calls fn(e) for the candidates with index in [begin, end) of the candidate list (or of the
// lattice, when every element is one).
template <class Fn>
inline void forCandidates(const RelaxProblem& p, size_t begin, size_t end, Fn&& fn) {
    if (p.candidates.empty()) {
        for (size_t e = begin; e < end; ++e) fn(e);
    } else {
        for (size_t i = begin; i < end; ++i) fn(size_t{p.candidates[i]});
    }
}

size_t candidateCount(const RelaxProblem& p) {
    return p.candidates.empty() ? p.count : p.candidates.size();
}

// fn(e) for every candidate, on all threads when `parallel` (fn must touch e's own data only).
template <class Fn>
void eachCandidate(const RelaxProblem& p, bool parallel, Fn&& fn) {
    if (!parallel) return forCandidates(p, 0, candidateCount(p), fn);
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, candidateCount(p), kGrain),
        [&](const tbb::blocked_range<size_t>& r) { forCandidates(p, r.begin(), r.end(), fn); });
}

}  // namespace

float relaxationDeltas(const RelaxProblem& p, float step, float* delta, bool parallel) {
    auto body = [&](size_t begin, size_t end) {
        float most = 0.0f;
        forCandidates(p, begin, end, [&](size_t e) {
            const uint8_t hold = p.hold[e];
            if (hold & kHold) {
                delta[e] = 0.0f;
                return;
            }
            const float xe = p.positions[e];
            const HalfLimits& le = p.limits[p.material[e]];
            float sum = 0.0f;
            int degree = 0;
            for (int d = 0; d < kDirections; ++d) {
                const int32_t n = p.neighbours[e * kDirections + d];
                if (n < 0) continue;
                sum += excess(p.axis, d, p.positions[n] - xe, le, p.limits[p.material[n]]);
                ++degree;
            }
            float dx = degree ? step * sum / static_cast<float>(degree) : 0.0f;
            if (std::fabs(dx) < p.settle) dx = 0.0f;
            if (dx != 0.0f && p.unsettled) p.unsettled[e] = 1;
            if (((hold & kNoDown) && dx < 0.0f) || ((hold & kNoUp) && dx > 0.0f)) dx = 0.0f;
            delta[e] = dx;
            most = std::max(most, std::fabs(dx));
        });
        return most;
    };
    if (!parallel) return body(0, candidateCount(p));
    // max is order-independent, so the parallel result equals the serial one bit for bit.
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, candidateCount(p), kGrain), 0.0f,
        [&](const tbb::blocked_range<size_t>& r, float m) {
            return std::max(m, body(r.begin(), r.end()));
        },
        [](float a, float b) { return std::max(a, b); });
}

namespace {

// One pass of keepHardLimits over moves `delta`: returns with `accepted` set for the moves no
// link objects to.
void acceptWithinHardLimits(const RelaxProblem& p, const float* delta, uint8_t* accepted,
                            std::vector<uint8_t>& next, bool parallel) {
    // Rounds: every move starts accepted; a link that would end further outside its hard
    // interval than it is now rejects the moves of both its elements; repeat with the moves
    // left until no link objects. The accepted set only shrinks, so this ends, and each round
    // reads the previous round's flags only (a Jacobi step), so the result is deterministic.
    // Non-candidates have no move (and are never accepted): only the candidates are set.
    eachCandidate(p, parallel, [&](size_t e) { accepted[e] = delta[e] != 0.0f; });
    auto objects = [&](size_t e) {
        const float xe = p.positions[e], moved = xe + delta[e];
        const HalfLimits& le = p.hardLimits[p.material[e]];
        for (int d = 0; d < kDirections; ++d) {
            const int32_t n = p.neighbours[e * kDirections + d];
            if (n < 0) continue;
            const HalfLimits& ln = p.hardLimits[p.material[n]];
            const float xn = p.positions[n];
            const float before = std::fabs(excess(p.axis, d, xn - xe, le, ln));
            const float after =
                std::fabs(excess(p.axis, d, xn + (accepted[n] ? delta[n] : 0.0f) - moved, le, ln));
            if (after > std::max(before, kHardTolerance)) return true;
        }
        return false;
    };
    // The first round looks at every moving element.
    // `next` is 2 where a move is rejected, 0 elsewhere (objects() reads `accepted` only).
    eachCandidate(p, parallel, [&](size_t e) { next[e] = accepted[e] && objects(e) ? 2 : 0; });
    std::vector<uint32_t> rejected;
    forCandidates(p, 0, candidateCount(p), [&](size_t e) {
        if (next[e]) rejected.push_back(uint32_t(e));
    });
    for (const uint32_t e : rejected) {
        accepted[e] = 0;
        next[e] = 0;
    }
    // A link objects from both of its ends in the same round (the check is symmetric), so both
    // moves go. Later rounds: an element's check reads only its own and its neighbours' flags,
    // so only the neighbours of what the last round rejected can change their answer; those
    // are checked (against the last round's flags, as a full sweep would) and nothing else.
    // The neighbour table is symmetric (a cut clears both ends), so "the neighbours of a
    // rejected element" are exactly the elements whose checks read its flag. From here on
    // `next` (all 0 again) marks the candidates of a round.
    std::vector<uint32_t> candidates, again;
    while (!rejected.empty()) {
        candidates.clear();
        for (const uint32_t e : rejected)
            for (int d = 0; d < kDirections; ++d) {
                const int32_t n = p.neighbours[size_t{e} * kDirections + d];
                if (n >= 0 && accepted[n] && !next[n]) {
                    next[n] = 1;
                    candidates.push_back(uint32_t(n));
                }
            }
        again.clear();
        for (const uint32_t c : candidates) {
            next[c] = 0;
            if (objects(c)) again.push_back(c);
        }
        for (const uint32_t e : again) accepted[e] = 0;
        rejected.swap(again);
    }
}

}  // namespace

size_t keepHardLimits(const RelaxProblem& p, float* delta, uint8_t* accepted, bool parallel) {
    std::vector<uint8_t> next(p.count);
    acceptWithinHardLimits(p, delta, accepted, next, parallel);
    size_t rejected = 0;
    forCandidates(p, 0, candidateCount(p), [&](size_t e) {
        if (!accepted[e] && delta[e] != 0.0f) {
            delta[e] = 0.0f;
            ++rejected;
        }
    });
    return rejected;
}

double axisEnergy(const RelaxProblem& p) {
    double energy = 0.0;
    for (size_t e = 0; e < p.count; ++e) {
        const HalfLimits& le = p.limits[p.material[e]];
        for (int d = 0; d < kDirections; d += 2) {  // each link once
            const int32_t n = p.neighbours[e * kDirections + d];
            if (n < 0) continue;
            const double ex =
                excess(p.axis, d, p.positions[n] - p.positions[e], le, p.limits[p.material[n]]);
            energy += ex * ex;
        }
    }
    return energy;
}

namespace {

RelaxProblem problemFor(const Lattice& lattice, int axis, const std::vector<HalfLimits>& limits,
                        const std::vector<uint8_t>& hold) {
    RelaxProblem p;
    p.axis = axis;
    p.count = lattice.size();
    p.neighbours = lattice.neighbours();
    p.material = lattice.materialIndices();
    p.limits = limits.data();
    p.hold = hold.data();
    p.positions = lattice.positions(axis);
    return p;
}

std::vector<uint8_t> holdMask(const Lattice& lattice, std::span<const uint32_t> held) {
    std::vector<uint8_t> hold(lattice.size());
    const uint8_t* flags = lattice.flags();
    for (size_t e = 0; e < lattice.size(); ++e)
        hold[e] = (flags[e] & (kPinned | kRemoved)) ? kHold : 0;
    for (const uint32_t e : held) hold[e] = kHold;
    return hold;
}

}  // namespace

double elasticEnergy(const Lattice& lattice) {
    const std::vector<uint8_t> hold = holdMask(lattice, {});
    double energy = 0.0;
    for (int c = 0; c < 3; ++c) {
        const std::vector<HalfLimits> lim = halfLimitsForAxis(lattice.materials(), c, true);
        energy += axisEnergy(problemFor(lattice, c, lim, hold));
    }
    return energy;
}

RelaxStats relax(Lattice& lattice, const RelaxOptions& options, std::span<const uint32_t> held,
                 std::span<const SlidingContact> sliding) {
    if (!(options.step > 0.0f && options.step <= 1.0f)) {
        throw ValueError("relax: step must be in (0, 1] (energy could grow otherwise), got " +
                         std::to_string(options.step));
    }
    if (options.iterations < 0) throw ValueError("relax: negative iteration count");
    if (!(options.settle >= 0.0f)) throw ValueError("relax: settle must be >= 0");
    for (size_t i = 0; i < options.candidates.size(); ++i) {
        if (options.candidates[i] >= lattice.size() ||
            (i > 0 && options.candidates[i] <= options.candidates[i - 1])) {
            throw ValueError("relax: candidates must be ascending elements of the lattice");
        }
    }
    for (const uint32_t e : held) {
        if (e >= lattice.size()) {
            throw ValueError("relax: held element " + std::to_string(e) + " out of range");
        }
    }
    for (const SlidingContact& s : sliding) {
        if (s.element >= lattice.size()) {
            throw ValueError("relax: sliding element " + std::to_string(s.element) +
                             " out of range");
        }
    }
    RelaxStats stats;
    const std::vector<uint8_t> baseHold = holdMask(lattice, held);
    std::vector<uint8_t> hold = baseHold;
    std::vector<uint8_t> unsettled(options.unsettled ? lattice.size() : 0, 0);
    std::vector<float> delta(lattice.size());
    std::vector<uint8_t> accepted(lattice.size()), next(lattice.size());
    for (int c = 0; c < 3; ++c) {
        const std::vector<HalfLimits> lim = halfLimitsForAxis(lattice.materials(), c, true);
        const std::vector<HalfLimits> hard = halfLimitsForAxis(lattice.materials(), c, false);
        // A normal component this small leaves the axis free (the surface is along it).
        constexpr float kAlongSurface = 0.05f;
        if (!sliding.empty()) {
            hold = baseHold;
            for (const SlidingContact& s : sliding) {
                uint8_t& h = hold[s.element];
                if (h & kHold) continue;
                if (s.normal[c] > kAlongSurface) h |= kNoDown;
                if (s.normal[c] < -kAlongSurface) h |= kNoUp;
            }
        }
        RelaxProblem p = problemFor(lattice, c, lim, hold);
        p.hardLimits = hard.data();
        p.candidates = options.candidates;
        p.settle = options.settle;
        p.unsettled = options.unsettled ? unsettled.data() : nullptr;
        if (options.measureEnergy) stats.energyBefore += axisEnergy(p);
        float* x = lattice.positions(c);
        float most = 0.0f;
        // The energy is a sum over axes of terms in one axis each, so the axes relax
        // independently; one delta buffer serves them in turn.
        for (int it = 0; it < options.iterations; ++it) {
            most = relaxationDeltas(p, options.step, delta.data(), options.parallel);
            if (most == 0.0f) break;
            // keepHardLimits, with its scratch kept across sweeps and no count.
            acceptWithinHardLimits(p, delta.data(), accepted.data(), next, options.parallel);
            eachCandidate(p, options.parallel, [&](size_t i) {
                if (!accepted[i]) delta[i] = 0.0f;
            });
            auto apply = [&](size_t b, size_t e) {
                forCandidates(p, b, e, [&](size_t i) { x[i] += delta[i]; });
            };
            if (options.unsettled && it + 1 == options.iterations) {
                // The last sweep's moves change their neighbours' next moves (the next call's);
                // earlier sweeps' are seen by the sweeps after them, which mark what still
                // wants to move.
                forCandidates(p, 0, candidateCount(p), [&](size_t i) {
                    if (delta[i] == 0.0f) return;
                    unsettled[i] = 1;
                    for (int d = 0; d < kDirections; ++d) {
                        const int32_t n = p.neighbours[i * kDirections + d];
                        if (n >= 0) unsettled[size_t(n)] = 1;
                    }
                });
            }
            if (options.parallel) {
                tbb::parallel_for(
                    tbb::blocked_range<size_t>(0, candidateCount(p), kGrain),
                    [&](const tbb::blocked_range<size_t>& r) { apply(r.begin(), r.end()); });
            } else {
                apply(0, candidateCount(p));
            }
        }
        stats.maxMove = std::max(stats.maxMove, most);
        if (options.measureEnergy) stats.energyAfter += axisEnergy(p);
    }
    stats.iterations = options.iterations;
    if (options.unsettled) {
        options.unsettled->clear();
        for (size_t e = 0; e < unsettled.size(); ++e)
            if (unsettled[e]) options.unsettled->push_back(uint32_t(e));
    }
    return stats;
}

}  // namespace vitreo::core
