#include "tools/studies/StudyChecks.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

namespace vitreo {

namespace {

// The measured gap against the prediction, on every row measured.
void checkGapAgreement(const std::vector<StudyRow>& rows, nlohmann::json& out) {
    int agree = 0, measured = 0;
    double worst = 0;
    for (const StudyRow& r : rows) {
        if (!r.measured.ok || !std::isfinite(r.predicted.gapPx)) continue;
        ++measured;
        const double tolPx = std::max(2.0, 0.05 / r.mmPerPx);
        const double err = std::abs(r.measured.gapPx - r.predicted.gapPx);
        worst = std::max(worst, err);
        agree += err <= tolPx ? 1 : 0;
    }
    out["measured_rows"] = measured;
    out["gap_within_tolerance"] = agree;
    out["gap_max_abs_error_px"] = worst;
    out["gap_tolerance"] = "max(2 px, 0.05 mm)";
}

// The rows grouped into lines along tip_height (equal in every other parameter), each sorted
// by tip_height.
std::map<std::string, std::vector<const StudyRow*>> tipHeightLines(
    const std::vector<StudyRow>& rows) {
    std::map<std::string, std::vector<const StudyRow*>> lines;
    for (const StudyRow& r : rows) {
        std::string k;
        for (int p = 0; p < kStudyParamCount; ++p)
            if (StudyParam(p) != StudyParam::TipHeight)
                k += std::to_string(r.config.values[std::size_t(p)]) + "|";
        lines[k].push_back(&r);
    }
    for (auto& [k, line] : lines)
        std::sort(line.begin(), line.end(), [](const StudyRow* a, const StudyRow* b) {
            return at(a->config.values, StudyParam::TipHeight) <
                   at(b->config.values, StudyParam::TipHeight);
        });
    return lines;
}

// Along tip_height: zero at contact, monotonic growth, wider penumbra.
void checkAlongTipHeight(const std::vector<StudyRow>& rows, nlohmann::json& out) {
    bool gapMonotonic = true, penumbraMonotonic = true, zeroAtContact = true;
    for (const auto& [k, line] : tipHeightLines(rows)) {
        for (std::size_t i = 0; i < line.size(); ++i) {
            const StudyRow& r = *line[i];
            if (!r.measured.ok) continue;
            if (at(r.config.values, StudyParam::TipHeight) == 0 && r.measured.gapPx > 1.0)
                zeroAtContact = false;
            if (i == 0 || !line[i - 1]->measured.ok) continue;
            const StudyRow& q = *line[i - 1];
            if (r.measured.gapPx < q.measured.gapPx) gapMonotonic = false;
            if (r.measured.penumbraPx < q.measured.penumbraPx) penumbraMonotonic = false;
        }
    }
    out["gap_zero_at_contact"] = zeroAtContact;
    out["gap_non_decreasing_with_tip_height"] = gapMonotonic;
    out["penumbra_non_decreasing_with_tip_height"] = penumbraMonotonic;
}

}  // namespace

nlohmann::json studyChecks(const std::vector<StudyRow>& rows, const std::vector<Sweep>& sweeps) {
    nlohmann::json out;
    checkGapAgreement(rows, out);
    const bool tipHeightSwept = std::any_of(sweeps.begin(), sweeps.end(), [](const Sweep& s) {
        return s.param == StudyParam::TipHeight;
    });
    if (tipHeightSwept) checkAlongTipHeight(rows, out);
    return out;
}

}  // namespace vitreo
