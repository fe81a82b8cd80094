// Wall-clock timing of the steps a command reports (sim_ms, render_ms, ...).
#pragma once

#include <chrono>

namespace vitreo {

using SteadyClock = std::chrono::steady_clock;

/// Milliseconds from `start` to now, on the monotonic clock.
inline double msSince(SteadyClock::time_point start) {
    return std::chrono::duration<double, std::milli>(SteadyClock::now() - start).count();
}

}  // namespace vitreo
