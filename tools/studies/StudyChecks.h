// What the shadow study should show, checked on its rows (the "checks" of summary.json): the gap
// measured from the pixels agrees with the prediction; along tip_height it is zero at contact
// and does not shrink as the tip rises, and the penumbra does not narrow.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "tools/studies/StudyRow.h"
#include "tools/studies/Sweep.h"

namespace vitreo {

/// The checks on `rows` (in configuration order) of a study swept by `sweeps`; the checks along
/// tip_height only when it is swept.
nlohmann::json studyChecks(const std::vector<StudyRow>& rows, const std::vector<Sweep>& sweeps);

}  // namespace vitreo
