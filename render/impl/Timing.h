// The renderer's one clock: wall-clock milliseconds of its passes, for FrameStats.
#pragma once

#include <chrono>

namespace vitreo::render::impl {

using Clock = std::chrono::steady_clock;

inline double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace vitreo::render::impl
