#include "tools/studies/StudyParams.h"

namespace vitreo {

namespace {

const std::array<StudyParamInfo, kStudyParamCount> kParams{{
    {StudyParam::TipHeight, "tip_height", "mm",
     "height of the vitrector's tip above the posterior pole, along the retina's normal"},
    {StudyParam::LampDistance, "lamp_distance", "mm",
     "distance from the lamp to the retina point it aims at"},
    {StudyParam::LampAngle, "lamp_angle", "deg",
     "angle between the lamp's offset from its aim and the retina's normal there"},
    {StudyParam::ConeAngle, "cone_angle", "deg", "full angle of the lamp's cone"},
    {StudyParam::SourceSize, "source_size", "mm", "diameter of the lamp (fibre end)"},
    {StudyParam::Gauge, "gauge", "G", "needle gauge of the vitrector (18-30)"},
    {StudyParam::Density, "density", "", "scale of the gel's extinction (0: no gel)"},
}};

}  // namespace

std::span<const StudyParamInfo, kStudyParamCount> studyParams() {
    return kParams;
}

const StudyParamInfo& studyParamInfo(StudyParam p) {
    return kParams[std::size_t(p)];
}

std::optional<StudyParam> findStudyParam(const std::string& name) {
    for (const StudyParamInfo& p : kParams)
        if (name == p.name) return p.param;
    return std::nullopt;
}

std::string studyParamNames() {
    std::string out;
    for (const StudyParamInfo& p : kParams) out += (out.empty() ? "" : ", ") + std::string(p.name);
    return out;
}

}  // namespace vitreo
