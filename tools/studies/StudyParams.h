// The parameters the shadow depth-cue study sweeps (`vitreo shadow-study --sweep NAME=...`), a
// value for each, and one configuration of them. The names are those of --sweep and of the
// columns of study.csv.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <string>

namespace vitreo {

enum class StudyParam { TipHeight, LampDistance, LampAngle, ConeAngle, SourceSize, Gauge, Density };
constexpr int kStudyParamCount = 7;

struct StudyParamInfo {
    StudyParam param;
    const char* name;  // as written in --sweep and in study.csv
    const char* unit;  // "mm", "deg", "" (gauge number, scale)
    const char* help;
};
/// Every parameter, in the order of StudyParam (the order of the columns of study.csv).
std::span<const StudyParamInfo, kStudyParamCount> studyParams();
const StudyParamInfo& studyParamInfo(StudyParam p);
/// Looks a parameter up by name; nullopt when unknown.
std::optional<StudyParam> findStudyParam(const std::string& name);
/// "tip_height, lamp_distance, ..." for error messages and --help.
std::string studyParamNames();

/// A value for every parameter.
using StudyValues = std::array<double, kStudyParamCount>;
inline double& at(StudyValues& v, StudyParam p) {
    return v[std::size_t(p)];
}
inline double at(const StudyValues& v, StudyParam p) {
    return v[std::size_t(p)];
}

/// One configuration of the study: its number (the row of study.csv) and its values.
struct StudyConfig {
    int index = 0;
    StudyValues values{};
};

}  // namespace vitreo
