// What `vitreo dataset --vary NAME=DIST` may vary: the shadow study's parameters
// (tools/studies/StudyParams.h) and, beyond them, the vitrector's place over the retina and the
// turn of its trocar, the light pipe's turn, the lamp's flux and colour, the fundus's seed and
// pigmentation and the number of dense gel opacities. One frame's values, drawn, checked and
// applied to the study scene.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/labels/Distribution.h"
#include "tools/studies/StudySetup.h"

namespace vitreo {

struct DatasetParamInfo {
    const char* name;
    const char* unit;
    double min, max;  // the values a frame may take (inclusive)
    bool integer;     // drawn values are rounded to the nearest integer
    const char* help;
};
/// Every parameter: the study's (in their order) and the dataset's own.
const std::vector<DatasetParamInfo>& datasetParams();
/// "tip_height, lamp_distance, ..." for messages.
std::string datasetParamNames();

/// One --vary: a parameter and its distribution.
struct Vary {
    std::string name;
    std::string text;  // as given
    Distribution distribution;
};
/// Parses NAME=DIST. Throws UsageError for an unknown name (listing the names) or a
/// malformed distribution.
Vary parseVary(const std::string& text);

/// One frame's values: every parameter (the scene's where not varied) and the opacities drawn.
struct DatasetFrame {
    int index = 0;
    std::map<std::string, double> values;
    std::vector<GelRegion> opacities;
    int redraws = 0;  // draws refused (out of range, out of view) before these
};

/// The scene's value of every parameter.
std::map<std::string, double> defaultDatasetValues(const StudySetup& setup);

/// Draws frame `index` from its stream: every --vary in order, until a draw is in range and
/// keeps the tip and its shadow in view (at most 1000 tries). Throws UsageError naming the
/// frame and the last reason when none does.
DatasetFrame drawDatasetFrame(const StudySetup& setup, const std::vector<Vary>& varies,
                              std::uint64_t seed, int index, int width, int height);

/// The study scene with a frame's values.
void applyDatasetFrame(const StudySetup& setup, const DatasetFrame& frame, Scene& scene);

/// The values and the opacities as JSON (dataset.json's "parameters").
nlohmann::json toJson(const DatasetFrame& frame);

}  // namespace vitreo
