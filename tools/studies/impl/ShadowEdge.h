// The width of a shadow's edge, taken the same way from a render (the measurement) and from the
// geometry (the prediction), so that the two compare like for like.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "tools/studies/impl/Numbers.h"

namespace vitreo::shadow_impl {

/// The centre of pixel (col, row): pixels cover [c, c + 1) x [r, r + 1).
inline Eigen::Vector2d pixelCentre(int col, int row) {
    return {col + 0.5, row + 0.5};
}

/// The outer edge of a shadow profile v(t) (lit = 1, NaN = not seen): from its minimum toward
/// +t, the 10-90 % width of the rise between the profile's local floor and ceiling about the
/// edge.
struct ShadowEdge {
    double width = kNaN, t10 = kNaN, t90 = kNaN, tMin = kNaN, vMin = kNaN;
};
/// NaN width when the profile has no minimum below 0.9, rises by less than 0.1 or to less than
/// 0.75 (no lit side seen), or does not rise to 90 % past it.
ShadowEdge outerEdge(const std::vector<double>& t, const std::vector<double>& v);

}  // namespace vitreo::shadow_impl
