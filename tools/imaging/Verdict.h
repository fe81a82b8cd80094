// The verdict on an image pair: idiff's thresholds turned into its exit codes.
#pragma once

#include "tools/imaging/ErrorMetrics.h"

namespace vitreo::diff {

/// The outcome for one image pair; the values are `vitreo diff`'s exit codes, worst highest.
enum class Verdict { Pass = 0, Warn = 1, Fail = 2, Mismatch = 3, Unreadable = 4 };
const char* toString(Verdict v);  ///< "pass", "warn", "fail", "mismatch", "unreadable"

/// idiff's decision: Fail when failPixels > failPercent% of the pixels or maxError > hardFail;
/// else Warn when warnPixels > warnPercent% or maxError > hardWarn; else Pass.
Verdict judge(const Metrics& m, const Thresholds& thresholds);

}  // namespace vitreo::diff
