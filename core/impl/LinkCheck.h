// The interval a link allows an element's coordinate, given its neighbour: what Classic
// ChainMail moves an element into (core/AxisSolve.cpp) and what the link checks measure
// (core/LinkCheck.cpp).
#pragma once

#include "core/ChainMail.h"

namespace vitreo::core::impl {

struct Interval {
    float lo, hi;
};

/// Allowed interval of element e's coordinate given its sponsor s, which sits in direction d
/// from e. lo, hi and sh are the link limits combined from both elements.
inline Interval allowed(int axis, int d, float xs, float lo, float hi, float sh) {
    if ((d >> 1) == axis) {
        // d even: s is the +axis neighbour, lo <= xs - xe <= hi; d odd: lo <= xe - xs <= hi.
        return (d & 1) ? Interval{xs + lo, xs + hi} : Interval{xs - hi, xs - lo};
    }
    return {xs - sh, xs + sh};
}

/// After a solve from an exact start (AxisProblem::exactStart) without conflicts, every link
/// holds exactly except, possibly, links of held elements: sponsors and pinned ones stay where
/// they are put, so a neighbour that moved away, or another held element, can leave their
/// link outside its limits. Whether those hold too, and so the next solve starts exact.
bool heldLinksHold(const AxisProblem& p);

}  // namespace vitreo::core::impl
