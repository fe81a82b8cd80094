#include "tools/studies/impl/ShadowEdge.h"

#include <cmath>
#include <utility>

namespace vitreo::shadow_impl {

ShadowEdge outerEdge(const std::vector<double>& t, const std::vector<double>& v) {
    ShadowEdge e;
    std::size_t iMin = v.size();
    for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isnan(v[i]) && (iMin == v.size() || v[i] < v[iMin])) iMin = i;
    if (iMin == v.size() || v[iMin] > 0.9) return e;
    e.tMin = t[iMin];
    e.vMin = v[iMin];
    // The first crossing of vMin + frac (1 - vMin) after sample `from`, linearly interpolated,
    // and the sample before it; NaN when the profile leaves the seen part first.
    auto level = [&](double frac, std::size_t from) -> std::pair<double, std::size_t> {
        const double target = e.vMin + frac * (1.0 - e.vMin);
        for (std::size_t i = from + 1; i < v.size(); ++i) {
            if (std::isnan(v[i]) || std::isnan(v[i - 1])) return {kNaN, i};
            if (v[i] >= target) {
                const double s = v[i] > v[i - 1] ? (target - v[i - 1]) / (v[i] - v[i - 1]) : 1.0;
                return {t[i - 1] + s * (t[i] - t[i - 1]), i - 1};
            }
        }
        return {kNaN, v.size()};
    };
    const auto [t10, i10] = level(0.1, iMin);
    if (std::isnan(t10)) return e;
    const double t90 = level(0.9, i10).first;
    if (std::isnan(t90)) return e;
    e.t10 = t10;
    e.t90 = t90;
    e.width = t90 - t10;
    return e;
}

}  // namespace vitreo::shadow_impl
