// Wall-clock timing of the steps a command reports (sim_ms, render_ms, ...).
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace vitreo {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds from `start` to now, on the monotonic clock.
inline double msSince(SteadyClock::time_point start) {
    return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

/// The median of timings (the mean of the middle two for an even count; 0 for none).
inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace vitreo
