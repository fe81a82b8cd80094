#include "tools/studies/impl/ShadowEdge.h"

#include <algorithm>
#include <cmath>

namespace vitreo::shadow_impl {

namespace {

// Where v crosses `target` going from sample i towards `step` (+1 or -1), linearly
// interpolated between the samples that bracket it; NaN when the profile becomes unseen (NaN)
// or ends first.
double crossing(const std::vector<double>& t, const std::vector<double>& v, std::size_t i, int step,
                double target, bool rising) {
    for (long j = long(i), k = long(i) + step; k >= 0 && k < long(v.size()); j = k, k += step) {
        const double a = v[std::size_t(j)], b = v[std::size_t(k)];
        if (std::isnan(a) || std::isnan(b)) return kNaN;
        const bool past = rising ? b >= target : b <= target;
        if (past) {
            const double s = b != a ? (target - a) / (b - a) : 1.0;
            return t[std::size_t(j)] +
                   std::clamp(s, 0.0, 1.0) * (t[std::size_t(k)] - t[std::size_t(j)]);
        }
    }
    return kNaN;
}

std::size_t nearestSample(const std::vector<double>& t, double at) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < t.size(); ++i)
        if (std::abs(t[i] - at) < std::abs(t[best] - at)) best = i;
    return best;
}

}  // namespace

ShadowEdge outerEdge(const std::vector<double>& t, const std::vector<double>& v) {
    ShadowEdge e;
    std::size_t iMin = v.size();
    for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isnan(v[i]) && (iMin == v.size() || v[i] < v[iMin])) iMin = i;
    if (iMin == v.size() || v[iMin] > 0.9) return e;
    e.tMin = t[iMin];
    e.vMin = v[iMin];
    // The ceiling: the highest seen level past the minimum, before the profile is hidden.
    double ceiling = v[iMin];
    for (std::size_t i = iMin + 1; i < v.size() && !std::isnan(v[i]); ++i)
        ceiling = std::max(ceiling, v[i]);
    double floor = e.vMin;
    // An edge needs its lit side: a profile that the unseen (the view's rim, a silhouette)
    // cuts off before it rises most of the way to the lamp's full light has none.
    if (ceiling - floor < 0.1 || ceiling < 0.75) return e;
    // The edge between the global floor and ceiling first; then, twice, between the floor and
    // ceiling within 1.5 widths (at least 3 px) of its middle, so that a floor that rises
    // towards the edge (gel glowing in front of the shadow) or a lit level that sags does not
    // stretch it.
    std::size_t from = iMin;
    for (int pass = 0; pass < 3; ++pass) {
        const double t50 = crossing(t, v, from, +1, floor + 0.5 * (ceiling - floor), true);
        if (std::isnan(t50)) return {kNaN, kNaN, kNaN, e.tMin, e.vMin};
        const std::size_t i50 = nearestSample(t, t50);
        const double t10 = crossing(t, v, i50, -1, floor + 0.1 * (ceiling - floor), false);
        const double t90 = crossing(t, v, i50, +1, floor + 0.9 * (ceiling - floor), true);
        if (std::isnan(t10) || std::isnan(t90)) return {kNaN, kNaN, kNaN, e.tMin, e.vMin};
        e.t10 = t10;
        e.t90 = t90;
        e.width = t90 - t10;
        if (pass == 2) break;
        const double window = std::max(3.0, 1.5 * e.width);
        double localFloor = kNaN, localCeiling = kNaN;
        for (std::size_t i = 0; i < v.size(); ++i) {
            if (std::isnan(v[i]) || t[i] < t50 - window || t[i] > t50 + window) continue;
            if (t[i] <= t50)
                localFloor = std::isnan(localFloor) ? v[i] : std::min(localFloor, v[i]);
            if (t[i] >= t50)
                localCeiling = std::isnan(localCeiling) ? v[i] : std::max(localCeiling, v[i]);
        }
        if (std::isnan(localFloor) || std::isnan(localCeiling) || localCeiling - localFloor < 0.1)
            break;
        floor = localFloor;
        ceiling = localCeiling;
        // Search the middle again from the floor's side of the edge.
        from = nearestSample(t, std::max(t.front(), t50 - window));
        while (from + 1 < v.size() && !(v[from] <= floor + 0.5 * (ceiling - floor))) ++from;
    }
    return e;
}

}  // namespace vitreo::shadow_impl
