// The sweeps of the shadow study: each `--sweep` a parameter and its values, and the
// configurations of several sweeps (every combination).
#pragma once

#include <string>
#include <vector>

#include "tools/studies/StudyParams.h"
#include "tools/studies/StudySetup.h"

namespace vitreo {

/// One --sweep: NAME=FROM:TO:STEP (inclusive; STEP may be negative when TO < FROM), NAME=V1,V2,...
/// or NAME=V.
struct Sweep {
    StudyParam param;
    std::string text;  // as given, for messages
    std::vector<double> values;
};
constexpr int kMaxSweepValues = 1000;
constexpr int kMaxConfigs = 10000;

/// Parses one --sweep. Throws UsageError naming it: unknown parameter, malformed numbers, an
/// empty range, a step of 0 or of the wrong sign, more than kMaxSweepValues values.
Sweep parseSweep(const std::string& text);

/// The configurations of the sweeps: every combination, the first sweep varying fastest;
/// parameters not swept keep the scene's values. Throws UsageError for a parameter swept twice
/// or more than kMaxConfigs configurations.
std::vector<StudyConfig> expandSweeps(const StudySetup& setup, const std::vector<Sweep>& sweeps);

}  // namespace vitreo
