// One configuration's result in the shadow study, and its two written forms: the JSON of
// DIR/rows/config_NNNN.json (read back when a study resumes) and a line of DIR/study.csv.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "tools/studies/ShadowMeasurement.h"
#include "tools/studies/ShadowPredictor.h"
#include "tools/studies/StudyParams.h"

namespace vitreo {

/// One configuration's result: what goes into study.csv and the contact sheet.
struct StudyRow {
    StudyConfig config;
    std::string key;  // identifies the study setup (scene, size, values): resumed rows must match
    ShadowPrediction predicted;
    ShadowMeasurement measured;
    double penumbraPxPredicted = 0, penumbraPxFormula = 0;
    double mmPerPx = 0;
};
nlohmann::json toJson(const StudyRow& row);
/// The inverse of toJson. Throws nlohmann::json's exceptions for a damaged row.
StudyRow rowFromJson(const nlohmann::json& j);
/// The CSV header and one line per row (fixed precision, so reruns give identical bytes).
std::string csvHeader();
std::string csvLine(const StudyRow& row);

}  // namespace vitreo
