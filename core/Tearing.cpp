#include "core/Tearing.h"

#include <algorithm>
#include <array>

#include "core/ChainMail.h"
#include "core/impl/LinkCheck.h"

namespace vitreo::core {

std::vector<ViolatedLink> violatedLinks(const Lattice& lattice, float tolerance,
                                        std::span<const uint32_t> around) {
    std::array<std::vector<HalfLimits>, 3> lim;
    std::array<std::vector<HalfTear>, 3> tear;
    for (int c = 0; c < 3; ++c) {
        lim[c] = halfLimitsForAxis(lattice.materials(), c);
        tear[c] = halfTearForAxis(lattice.materials(), c);
    }
    const uint16_t* mat = lattice.materialIndices();
    std::vector<ViolatedLink> out;
    // The link from e (its lower element) toward +d, on all three axes.
    auto check = [&](uint32_t e, int d) {
        const int32_t n = lattice.neighbour(e, d);
        if (n < 0) return;
        float worst = 0;
        bool past = false;
        for (int c = 0; c < 3; ++c) {
            const HalfLimits a = lim[c][mat[e]], b = lim[c][mat[n]];
            const float* x = lattice.positions(c);
            const impl::Interval iv =
                impl::allowed(c, d, x[n], a.lo + b.lo, a.hi + b.hi, a.shear + b.shear);
            // n is e's + neighbour (d even): e below its interval stretches the link, above
            // it compresses it.
            const float below = iv.lo - x[e], above = x[e] - iv.hi;
            const float excess = std::max(below, above);
            if (!(excess > tolerance)) continue;
            worst = std::max(worst, excess);
            const HalfTear ta = tear[c][mat[e]], tb = tear[c][mat[n]];
            const float margin = axisOf(d) != c   ? ta.shear + tb.shear
                                 : below >= above ? ta.stretch + tb.stretch
                                                  : ta.compress + tb.compress;
            if (excess > margin + tolerance) past = true;
        }
        if (worst > 0) out.push_back({e, uint8_t(d), worst, past});
    };
    if (around.empty()) {
        for (size_t e = 0; e < lattice.size(); ++e)
            for (int d = 0; d < kDirections; d += 2) check(uint32_t(e), d);
        return out;
    }
    // Each link of the given elements once, from its lower end: one bit per + direction.
    std::vector<uint8_t> owned(lattice.size(), 0);
    for (const uint32_t e : around)
        for (int d = 0; d < kDirections; ++d) {
            const int32_t n = lattice.neighbour(e, d);
            if (n < 0) continue;
            const size_t lower = (d & 1) ? size_t(n) : size_t{e};
            owned[lower] |= uint8_t(1u << (d >> 1));
        }
    for (size_t e = 0; e < owned.size(); ++e)
        for (uint8_t bits = owned[e]; bits; bits &= uint8_t(bits - 1))
            check(uint32_t(e), 2 * __builtin_ctz(bits));
    return out;
}

size_t tearLinks(Lattice& lattice, std::span<const ViolatedLink> links) {
    size_t torn = 0;
    for (const ViolatedLink& l : links) torn += lattice.tear(l.element, l.dir) ? 1 : 0;
    return torn;
}

}  // namespace vitreo::core
