// The dataset's parameters: the table, the draws and their application to the study scene.
#include "tools/labels/DatasetParams.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/Error.h"

namespace vitreo {

namespace {

constexpr int kMaxTries = 1000;

std::string formatG(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}
constexpr int kMaxOpacities = 20;

std::vector<DatasetParamInfo> makeTable() {
    // The study's parameters keep their names and units; these bounds catch typing errors,
    // validateConfig checks the geometry.
    std::vector<DatasetParamInfo> t;
    for (const StudyParamInfo& s : studyParams()) {
        double lo = 0, hi = 0;
        switch (s.param) {
            case StudyParam::TipHeight:
                lo = 0, hi = 20;
                break;
            case StudyParam::LampDistance:
                lo = 0.5, hi = 20;
                break;
            case StudyParam::LampAngle:
                lo = 0, hi = 89;
                break;
            case StudyParam::ConeAngle:
                lo = 1, hi = 170;
                break;
            case StudyParam::SourceSize:
                lo = 0, hi = 5;
                break;
            case StudyParam::Gauge:
                lo = 18, hi = 30;
                break;
            case StudyParam::Density:
                lo = 0, hi = 20;
                break;
        }
        t.push_back({s.name, s.unit, lo, hi, s.param == StudyParam::Gauge, s.help});
    }
    t.push_back({"tip_x", "mm", -8, 8, false,
                 "the vitrector's foot on the retina, right (+x) of the posterior pole"});
    t.push_back({"tip_y", "mm", -8, 8, false,
                 "the vitrector's foot on the retina, up (+y) from the posterior pole"});
    t.push_back({"vitrector_turn", "deg", -90, 90, false,
                 "the vitrector's trocar turned about the eye's axis (its shaft's direction)"});
    t.push_back({"lamp_turn", "deg", -90, 90, false,
                 "the light pipe turned about the eye's axis (its aim and side)"});
    t.push_back({"lamp_flux", "lm", 0, 200, false, "the light pipe's flux"});
    t.push_back({"lamp_red", "", 0, 1, false, "the lamp's colour, red (relative)"});
    t.push_back({"lamp_green", "", 0, 1, false, "the lamp's colour, green (relative)"});
    t.push_back({"lamp_blue", "", 0, 1, false, "the lamp's colour, blue (relative)"});
    t.push_back({"fundus_seed", "", 0, 2147483647, true, "the procedural fundus's seed"});
    t.push_back({"pigmentation", "", 0, 1, false, "the fundus's pigmentation"});
    t.push_back({"opacities", "", 0, kMaxOpacities, true,
                 "dense gel opacities (spheres of 0.3-1 mm radius) placed at random"});
    return t;
}

const DatasetParamInfo* findParam(const std::string& name) {
    for (const DatasetParamInfo& p : datasetParams())
        if (name == p.name) return &p;
    return nullptr;
}

// The study's setup with its pole moved under the frame's foot (tip_x, tip_y): the tip rises
// along the retina's normal there, its shaft from the trocar, and the study's checks hold there.
StudySetup movedSetup(const StudySetup& setup, const std::map<std::string, double>& v) {
    StudySetup moved = setup;
    const Eigen::AngleAxisd lampTurn(v.at("lamp_turn") * M_PI / 180.0, Eigen::Vector3d::UnitZ());
    moved.lampAim = lampTurn * setup.lampAim;
    moved.lampSide = lampTurn * setup.lampSide;
    std::optional<Eigen::Vector3d>& port = moved.scene.instruments[setup.vitrector].portMm;
    if (port)
        port = Eigen::AngleAxisd(v.at("vitrector_turn") * M_PI / 180.0, Eigen::Vector3d::UnitZ()) *
               *port;
    const double R = setup.retinaRadiusMm, x = v.at("tip_x"), y = v.at("tip_y");
    const double z2 = R * R - x * x - y * y;
    if (z2 <= 0) return moved;
    moved.pole = Eigen::Vector3d(x, y, -std::sqrt(z2));
    moved.normal = -moved.pole / R;
    return moved;
}

StudyConfig studyConfigOf(const StudySetup& setup, const DatasetFrame& frame) {
    StudyConfig c{frame.index, setup.defaults};
    for (const StudyParamInfo& s : studyParams()) at(c.values, s.param) = frame.values.at(s.name);
    return c;
}

// Throws UsageError when a value is out of its bounds or the geometry fails the study's checks.
void check(const StudySetup& setup, const DatasetFrame& frame, int width, int height) {
    for (const DatasetParamInfo& p : datasetParams()) {
        const double v = frame.values.at(p.name);
        if (!(v >= p.min && v <= p.max))
            throw UsageError(std::string(p.name) + " = " + formatG(v) + " is outside [" +
                             formatG(p.min) + ", " + formatG(p.max) + "]");
    }
    const double x = frame.values.at("tip_x"), y = frame.values.at("tip_y");
    if (std::hypot(x, y) > 0.7 * setup.retinaRadiusMm)
        throw UsageError("tip_x, tip_y = " + formatG(x) + ", " + formatG(y) +
                         " mm is too far from the pole (at most 0.7 of the retina's radius)");
    validateConfig(movedSetup(setup, frame.values), studyConfigOf(setup, frame), width, height);
}

}  // namespace

const std::vector<DatasetParamInfo>& datasetParams() {
    static const std::vector<DatasetParamInfo> table = makeTable();
    return table;
}

std::string datasetParamNames() {
    std::string s;
    for (const DatasetParamInfo& p : datasetParams())
        s += (s.empty() ? "" : ", ") + std::string(p.name);
    return s;
}

Vary parseVary(const std::string& text) {
    const std::size_t eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError("--vary '" + text +
                         "': expected NAME=DIST (names: " + datasetParamNames() + ")");
    Vary v{text.substr(0, eq), text, {}};
    if (!findParam(v.name))
        throw UsageError("--vary '" + text + "': unknown parameter '" + v.name +
                         "' (names: " + datasetParamNames() + ")");
    v.distribution = parseDistribution(text.substr(eq + 1), "--vary " + v.name);
    return v;
}

std::map<std::string, double> defaultDatasetValues(const StudySetup& setup) {
    std::map<std::string, double> v;
    for (const StudyParamInfo& s : studyParams()) v[s.name] = at(setup.defaults, s.param);
    const Scene& scene = setup.scene;
    v["tip_x"] = setup.pole.x();
    v["tip_y"] = setup.pole.y();
    const LampSpec& lamp = *scene.instruments[setup.lightPipe].lamp;
    v["vitrector_turn"] = 0;
    v["lamp_turn"] = 0;
    v["lamp_flux"] = lamp.fluxLm;
    v["lamp_red"] = lamp.color.x();
    v["lamp_green"] = lamp.color.y();
    v["lamp_blue"] = lamp.color.z();
    v["fundus_seed"] = scene.eye.fundusSeed;
    v["pigmentation"] = scene.eye.pigmentation;
    v["opacities"] = 0;
    return v;
}

DatasetFrame drawDatasetFrame(const StudySetup& setup, const std::vector<Vary>& varies,
                              std::uint64_t seed, int index, int width, int height) {
    FrameRandom random(seed, std::uint64_t(index));
    std::string lastReason;
    for (int attempt = 0; attempt < kMaxTries; ++attempt) {
        DatasetFrame f;
        f.index = index;
        f.redraws = attempt;
        f.values = defaultDatasetValues(setup);
        for (const Vary& v : varies) {
            double value = draw(v.distribution, random);
            if (findParam(v.name)->integer) value = std::round(value);
            f.values[v.name] = value;
        }
        // The opacities: centres uniform in the ball 3 mm inside the retina (by rejection),
        // radii uniform in [0.3, 1] mm.
        const int count = int(std::clamp(f.values["opacities"], 0.0, double(kMaxOpacities)));
        const double ball = setup.retinaRadiusMm - 3.0;
        for (int k = 0; k < count; ++k) {
            Eigen::Vector3d c;
            do {
                c = Eigen::Vector3d(2 * random.uniform() - 1, 2 * random.uniform() - 1,
                                    2 * random.uniform() - 1);
            } while (c.squaredNorm() > 1.0);
            GelRegion g;
            g.shape = GelRegion::Shape::Sphere;
            g.centerMm = ball * c;
            g.radiusMm = 0.3 + 0.7 * random.uniform();
            g.density = 0.9;
            f.opacities.push_back(g);
        }
        try {
            check(setup, f, width, height);
            return f;
        } catch (const UsageError& e) {
            lastReason = e.what();
        }
    }
    throw UsageError("dataset frame " + std::to_string(index) + ": no draw of the --vary " +
                     "distributions in " + std::to_string(kMaxTries) +
                     " tries gives a valid scene; the last: " + lastReason);
}

void applyDatasetFrame(const StudySetup& setup, const DatasetFrame& frame, Scene& scene) {
    const std::map<std::string, double>& v = frame.values;
    applyConfig(movedSetup(setup, v), studyConfigOf(setup, frame), scene);
    LampSpec& lamp = *scene.instruments[setup.lightPipe].lamp;
    if (v.at("lamp_flux") != setup.scene.instruments[setup.lightPipe].lamp->fluxLm)
        lamp.intensityCd.reset();  // the flux sets the intensity
    lamp.fluxLm = v.at("lamp_flux");
    lamp.color = Eigen::Vector3d(v.at("lamp_red"), v.at("lamp_green"), v.at("lamp_blue"));
    scene.eye.fundusSeed = std::uint32_t(v.at("fundus_seed"));
    scene.eye.pigmentation = v.at("pigmentation");
    scene.vitreous.regions.insert(scene.vitreous.regions.end(), frame.opacities.begin(),
                                  frame.opacities.end());
}

nlohmann::json toJson(const DatasetFrame& frame) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [name, value] : frame.values) j[name] = value;
    nlohmann::json opacities = nlohmann::json::array();
    for (const GelRegion& g : frame.opacities)
        opacities.push_back({{"center_mm", {g.centerMm.x(), g.centerMm.y(), g.centerMm.z()}},
                             {"radius_mm", g.radiusMm},
                             {"density", g.density}});
    j["opacity_regions"] = opacities;
    return j;
}

}  // namespace vitreo
