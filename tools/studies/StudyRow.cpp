#include "tools/studies/StudyRow.h"

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "tools/studies/impl/Numbers.h"

namespace vitreo {

using shadow_impl::formatG;
using shadow_impl::kNaN;

namespace {

nlohmann::json vec(const Eigen::Vector2d& v) {
    return {v.x(), v.y()};
}
Eigen::Vector2d vec(const nlohmann::json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>()};
}
// JSON has no NaN: null.
nlohmann::json num(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
double num(const nlohmann::json& j) {
    return j.is_null() ? kNaN : j.get<double>();
}

nlohmann::json predictedJson(const StudyRow& row) {
    const ShadowPrediction& p = row.predicted;
    return {{"apex_px", vec(p.apexPx)},
            {"apex_shadow_px", vec(p.apexShadowPx)},
            {"point_gap_px", num(p.pointGapPx)},
            {"point_gap_mm", num(p.pointGapMm)},
            {"tip_px", vec(p.tipPx)},
            {"tip_end_px", vec(p.tipEndPx)},
            {"shadow_tip_px", vec(p.shadowTipPx)},
            {"gap_px", num(p.gapPx)},
            {"gap_mm", num(p.gapMm)},
            {"foot_to_shadow_mm", num(p.footToShadowMm)},
            {"penumbra_edge_px", vec(p.penumbraEdgePx)},
            {"hard_gap_px", num(p.hardGapPx)},
            {"mm_per_px", num(p.mmPerPx)},
            {"penumbra_px", num(p.penumbraPx)},
            {"penumbra_formula_px", num(row.penumbraPxFormula)}};
}

nlohmann::json measuredJson(const ShadowMeasurement& m) {
    return {{"ok", m.ok},
            {"failure", m.failure},
            {"tip_px", vec(m.tipPx)},
            {"tip_end_px", vec(m.tipEndPx)},
            {"shadow_tip_px", vec(m.shadowTipPx)},
            {"gap_px", num(m.gapPx)},
            {"gap_mm", num(m.gapMm)},
            {"foot_to_shadow_mm", num(m.footToShadowMm)},
            {"section_centre_px", vec(m.sectionCentre)},
            {"section_outward", vec(m.sectionOutward)},
            {"section_half_length_px", num(m.sectionHalfLengthPx)},
            {"edge10_px", vec(m.edge10)},
            {"edge90_px", vec(m.edge90)},
            {"penumbra_px", num(m.penumbraPx)},
            {"contrast", num(m.contrast)},
            {"silhouette_pixels", m.silhouettePixels},
            {"shadow_pixels", m.shadowPixels}};
}

void readPredicted(const nlohmann::json& p, StudyRow& row) {
    row.predicted.apexPx = vec(p.at("apex_px"));
    row.predicted.apexShadowPx = vec(p.at("apex_shadow_px"));
    row.predicted.pointGapPx = num(p.at("point_gap_px"));
    row.predicted.pointGapMm = num(p.at("point_gap_mm"));
    row.predicted.tipPx = vec(p.at("tip_px"));
    row.predicted.tipEndPx = vec(p.at("tip_end_px"));
    row.predicted.shadowTipPx = vec(p.at("shadow_tip_px"));
    row.predicted.gapPx = num(p.at("gap_px"));
    row.predicted.gapMm = num(p.at("gap_mm"));
    row.predicted.footToShadowMm = num(p.at("foot_to_shadow_mm"));
    row.predicted.penumbraEdgePx = vec(p.at("penumbra_edge_px"));
    row.predicted.hardGapPx = num(p.at("hard_gap_px"));
    row.predicted.mmPerPx = num(p.at("mm_per_px"));
    row.predicted.penumbraPx = num(p.at("penumbra_px"));
    row.penumbraPxFormula = num(p.at("penumbra_formula_px"));
}

ShadowMeasurement measuredFromJson(const nlohmann::json& m) {
    ShadowMeasurement out;
    out.ok = m.at("ok").get<bool>();
    out.failure = m.at("failure").get<std::string>();
    out.tipPx = vec(m.at("tip_px"));
    out.tipEndPx = vec(m.at("tip_end_px"));
    out.shadowTipPx = vec(m.at("shadow_tip_px"));
    out.gapPx = num(m.at("gap_px"));
    out.gapMm = num(m.at("gap_mm"));
    out.footToShadowMm = num(m.at("foot_to_shadow_mm"));
    out.sectionCentre = vec(m.at("section_centre_px"));
    out.sectionOutward = vec(m.at("section_outward"));
    out.sectionHalfLengthPx = num(m.at("section_half_length_px"));
    out.edge10 = vec(m.at("edge10_px"));
    out.edge90 = vec(m.at("edge90_px"));
    out.penumbraPx = num(m.at("penumbra_px"));
    out.contrast = num(m.at("contrast"));
    out.silhouettePixels = m.at("silhouette_pixels").get<int>();
    out.shadowPixels = m.at("shadow_pixels").get<int>();
    return out;
}

// A CSV number with `digits` decimals, empty for NaN; never "-0.000", so that the same value
// always prints the same.
std::string fixed(double v, int digits) {
    if (!std::isfinite(v)) return "";
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*f", digits, v);
    if (std::string(buf).find_first_not_of("-0.") == std::string::npos) {
        std::snprintf(buf, sizeof buf, "%.*f", digits, 0.0);
    }
    return buf;
}

}  // namespace

nlohmann::json toJson(const StudyRow& row) {
    nlohmann::json values;
    for (const StudyParamInfo& p : studyParams()) values[p.name] = at(row.config.values, p.param);
    nlohmann::json j{{"config", row.config.index},
                     {"key", row.key},
                     {"values", values},
                     {"predicted", predictedJson(row)},
                     {"measured", measuredJson(row.measured)},
                     {"mm_per_px", num(row.mmPerPx)}};
    if (row.stereo)
        j["stereo"] = {{"disparity_px_measured", num(row.stereo->tipMeasured)},
                       {"disparity_px_predicted", num(row.stereo->tipPredicted)},
                       {"shadow_disparity_px_measured", num(row.stereo->shadowMeasured)},
                       {"shadow_disparity_px_predicted", num(row.stereo->shadowPredicted)},
                       {"apex_disparity_px", num(row.stereo->apexPredicted)}};
    return j;
}

StudyRow rowFromJson(const nlohmann::json& j) {
    StudyRow row;
    row.config.index = j.at("config").get<int>();
    row.key = j.at("key").get<std::string>();
    for (const StudyParamInfo& p : studyParams())
        at(row.config.values, p.param) = j.at("values").at(p.name).get<double>();
    readPredicted(j.at("predicted"), row);
    row.measured = measuredFromJson(j.at("measured"));
    row.mmPerPx = num(j.at("mm_per_px"));
    if (j.contains("stereo")) {
        const nlohmann::json& st = j.at("stereo");
        row.stereo =
            StereoCue{num(st.at("disparity_px_measured")), num(st.at("disparity_px_predicted")),
                      num(st.at("shadow_disparity_px_measured")),
                      num(st.at("shadow_disparity_px_predicted")), num(st.at("apex_disparity_px"))};
    }
    return row;
}

std::string csvHeader() {
    std::string h = "config";
    for (const StudyParamInfo& p : studyParams()) h += std::string(",") + p.name;
    h += ",gap_px_measured,gap_px_predicted,gap_mm_measured,gap_mm_predicted,"
         "penumbra_px_measured,penumbra_px_predicted,contrast,"
         "gap_px_point,gap_mm_point,gap_px_hard,penumbra_px_formula,"
         "penumbra_mm_measured,penumbra_mm_predicted,mm_per_px,"
         "tip_x_px,tip_y_px,shadow_tip_x_px,shadow_tip_y_px,measured,"
         "foot_to_shadow_mm_measured,foot_to_shadow_mm_predicted,"
         "disparity_px_measured,disparity_px_predicted,"
         "shadow_disparity_px_measured,shadow_disparity_px_predicted";
    return h;
}

std::string csvLine(const StudyRow& row) {
    const ShadowPrediction& p = row.predicted;
    const ShadowMeasurement& m = row.measured;
    const double nan = kNaN;
    std::string line = std::to_string(row.config.index);
    for (const StudyParamInfo& q : studyParams())
        line += "," + formatG(at(row.config.values, q.param));
    const std::vector<std::pair<double, int>> cols{{m.ok ? m.gapPx : nan, 3},
                                                   {p.gapPx, 3},
                                                   {m.ok ? m.gapMm : nan, 4},
                                                   {p.gapMm, 4},
                                                   {m.ok ? m.penumbraPx : nan, 3},
                                                   {p.penumbraPx, 3},
                                                   {m.ok ? m.contrast : nan, 4},
                                                   {p.pointGapPx, 3},
                                                   {p.pointGapMm, 4},
                                                   {p.hardGapPx, 3},
                                                   {row.penumbraPxFormula, 3},
                                                   {m.ok ? m.penumbraPx * row.mmPerPx : nan, 4},
                                                   {p.penumbraPx * row.mmPerPx, 4},
                                                   {row.mmPerPx, 5},
                                                   {m.ok ? m.tipPx.x() : nan, 2},
                                                   {m.ok ? m.tipPx.y() : nan, 2},
                                                   {m.ok ? m.shadowTipPx.x() : nan, 2},
                                                   {m.ok ? m.shadowTipPx.y() : nan, 2}};
    for (const auto& [v, d] : cols) line += "," + fixed(v, d);
    line += m.ok ? ",1" : ",0";
    line += "," + fixed(m.ok ? m.footToShadowMm : nan, 4) + "," + fixed(p.footToShadowMm, 4);
    const StereoCue none{nan, nan, nan, nan, nan};
    const StereoCue& st = row.stereo ? *row.stereo : none;
    for (double v : {st.tipMeasured, st.tipPredicted, st.shadowMeasured, st.shadowPredicted})
        line += "," + fixed(v, 3);
    return line;
}

}  // namespace vitreo
