// Small numeric helpers shared by the shadow study's files: constants, the "%g" text of a value
// as messages and study.csv print it, and the rounding that makes range values print as written.
#pragma once

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>

namespace vitreo::shadow_impl {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kDeg = std::numbers::pi / 180.0;

/// `v` as printf's "%g" writes it.
inline std::string formatG(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

/// `v` rounded to 1e-9, so that the values of a range with 0.1 steps print as written.
inline double tidy(double v) {
    return std::round(v * 1e9) / 1e9;
}

}  // namespace vitreo::shadow_impl
