// One configuration's result in the shadow study, and its two written forms: the JSON of
// DIR/rows/config_NNNN.json (read back when a study resumes) and a line of DIR/study.csv.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "tools/studies/ShadowMeasurement.h"
#include "tools/studies/ShadowPredictor.h"
#include "tools/studies/StudyParams.h"

namespace vitreo {

/// The stereo cue of a configuration (`shadow-study --stereo`): horizontal disparities
/// x_left - x_right (px) of the tip (the silhouette's end) and of the shadow's tip, measured in
/// the two views' renders and predicted from their geometry by the same reading
/// (ShadowMeasurement.h), and of the apex's projections.
struct StereoCue {
    double tipMeasured = 0, tipPredicted = 0, shadowMeasured = 0, shadowPredicted = 0;
    double apexPredicted = 0;
};

/// One configuration's result: what goes into study.csv and the contact sheet.
struct StudyRow {
    StudyConfig config;
    std::string key;  // identifies the study setup (scene, size, values): resumed rows must match
    ShadowPrediction predicted;
    ShadowMeasurement measured;
    double penumbraPxFormula = 0;  // the estimate D h / (H - h) of scenes/README.md
    double mmPerPx = 0;
    std::optional<StereoCue> stereo;
};
nlohmann::json toJson(const StudyRow& row);
/// The inverse of toJson. Throws nlohmann::json's exceptions for a damaged row.
StudyRow rowFromJson(const nlohmann::json& j);
/// The CSV header and one line per row (fixed precision, so reruns give identical bytes).
std::string csvHeader();
std::string csvLine(const StudyRow& row);

}  // namespace vitreo
