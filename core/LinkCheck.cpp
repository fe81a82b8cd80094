// Link checks: every link of a lattice against its hard limits (checkLinks: what Enhanced
// ChainMail keeps and Classic ChainMail can break in inhomogeneous material, see
// core/ChainMail.h), and the held elements' links after an exact solve (heldLinksHold:
// whether the next solve starts exact).
#include "core/impl/LinkCheck.h"

#include <algorithm>
#include <vector>

#include "core/ChainMail.h"

namespace vitreo::core {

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
                const impl::Interval iv =
                    impl::allowed(c, d, x[n], a.lo + b.lo, a.hi + b.hi, a.shear + b.shear);
                const float excess = std::max(iv.lo - x[e], x[e] - iv.hi);
                ++check.links;
                if (excess > tolerance) ++check.violated;
                check.maxExcess = std::max(check.maxExcess, excess);
            }
        }
    }
    return check;
}

namespace impl {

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

}  // namespace impl

}  // namespace vitreo::core
