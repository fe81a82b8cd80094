// `vitreo shadow-study`: sweeps scene parameters, renders each configuration four ways (with
// everything; instruments without shadows; instruments hidden; and with the lamp off), measures
// the shadow depth cue from the pixels and predicts it by geometry (tools/studies/ShadowStudy.h).
//
// Configurations are independent: --jobs N runs them in N worker processes (this program
// re-executed through /proc/self/exe with a hidden option naming the configurations), each
// writing DIR/renders/config_NNNN.png and then DIR/rows/config_NNNN.json atomically. A rerun
// keeps the rows that match the study and renders only the rest; then the parent merges the
// rows into DIR/study.csv, DIR/study.png, DIR/contact_sheet.png and DIR/summary.json.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <thread>

#include "core/Error.h"
#include "core/Hash.h"
#include "tools/commands/Commands.h"
#include "tools/commands/WorkerProcesses.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/Cli.h"
#include "tools/common/MemoryBudget.h"
#include "tools/common/Progress.h"
#include "tools/common/ReadFile.h"
#include "tools/common/Timing.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/Plot.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/VitreousField.h"
#include "tools/studies/ShadowStudy.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

// Hidden: the configurations a worker process renders ("3,5,7").
constexpr const char* kWorkerOption = "--internal-worker-configs";

std::string configName(int index, const char* ext) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "config_%04d.%s", index, ext);
    return buf;
}

struct StudyOptions {
    fs::path sceneFile, outDir;
    int width = 0, height = 0;
    render::GlBackend backend = render::GlBackend::OSMesa;
    bool quiet = false;
    bool stereo = false;  // also the microscope's two views: the tip's and shadow's disparity
    std::string keyBase;  // scene fingerprint and image size
};

std::string rowKey(const StudyOptions& o, const StudyConfig& c) {
    std::string key = o.keyBase;
    for (int p = 0; p < kStudyParamCount; ++p) {
        char buf[40];
        std::snprintf(buf, sizeof buf, "|%.9g", c.values[std::size_t(p)]);
        key += buf;
    }
    return key;
}

std::optional<StudyRow> readRow(const fs::path& file, const std::string& key) {
    std::error_code ec;
    if (!fs::exists(file, ec)) return std::nullopt;
    try {
        StudyRow row = rowFromJson(nlohmann::json::parse(readFileText(file)));
        if (row.key != key) return std::nullopt;
        return row;
    } catch (const std::exception&) {
        return std::nullopt;  // a damaged or unreadable row is rendered again
    }
}

// Renders, measures and predicts `todo` in this process with one GL context.
// What rendering a study needs, made once: everything that can fail on bad input (the
// meshes, the fundus image, the gel, the GL context) fails while it is made.
struct StudyRendering {
    StudyRendering(const StudySetup& setup, const StudyOptions& o)
        : work(setup.scene),
          renderer(work, o.backend, o.width, o.height),
          gel(buildVitreous(setup.scene)) {}
    Scene work;  // the renderer reads the configured scene through this reference
    SceneRenderer renderer;
    VitreousGrids gel;  // the rest gel
};

void renderConfigs(const StudySetup& setup, StudyRendering& rendering,
                   const std::vector<StudyConfig>& todo, const StudyOptions& o) {
    Scene& work = rendering.work;
    SceneRenderer& renderer = rendering.renderer;
    const VitreousGrids& gel = rendering.gel;
    const render::Mesh& mesh = renderer.instrumentMesh(setup.vitrector);
    const PixelProjector projector(renderer.camera(0.0), o.width, o.height, renderer.lens(0.0));
    // Renders without instruments depend only on the lamp and the gel: keep them.
    std::map<std::string, cv::Mat> noInstruments, noLamp;
    auto cacheKey = [](const StudyConfig& c, std::initializer_list<StudyParam> params) {
        std::string k;
        for (StudyParam p : params) k += std::to_string(at(c.values, p)) + "|";
        return k;
    };
    for (const StudyConfig& c : todo) {
        if (interrupted()) return;
        applyConfig(setup, c, work);
        renderer.updateGelOptics();
        const std::vector<PoseKey> poses = posesAt(work, 0.0);
        // Without extinction the gel is invisible: skip its ray march.
        const openvdb::FloatGrid* density =
            at(c.values, StudyParam::Density) > 0 ? gel.density.get() : nullptr;
        auto renderImages = [&](StereoView view) {
            StudyImages images;
            renderer.setInstrumentsVisible(true);
            renderer.setInstrumentShadows(true);
            images.full = renderer.renderFrame(density, poses, 0.0, false, view);
            renderer.setInstrumentShadows(false);
            images.noShadow = renderer.renderFrame(density, poses, 0.0, false, view);
            renderer.setInstrumentsVisible(false);
            const std::string viewKey = std::to_string(int(view)) + "|";
            const std::string lampKey =
                viewKey + cacheKey(c, {StudyParam::LampDistance, StudyParam::LampAngle,
                                       StudyParam::ConeAngle, StudyParam::Density});
            if (!noInstruments.count(lampKey))
                noInstruments[lampKey] = renderer.renderFrame(density, poses, 0.0, false, view);
            images.noInstruments = noInstruments[lampKey];
            const std::string gelKey = viewKey + cacheKey(c, {StudyParam::Density});
            if (!noLamp.count(gelKey)) {
                LampSpec& lamp = *work.instruments[setup.lightPipe].lamp;
                const LampSpec on = lamp;
                lamp.intensityCd = 0.0;
                noLamp[gelKey] = renderer.renderFrame(density, poses, 0.0, false, view);
                lamp = on;
            }
            images.noLamp = noLamp[gelKey];
            return images;
        };
        const Eigen::Vector3d apex = poses[setup.vitrector].tipMm;
        const StudyImages images = renderImages(StereoView::Centre);

        StudyRow row;
        row.config = c;
        row.key = rowKey(o, c);
        const ShadowPredictor predictor(setup, work, mesh, projector);
        row.predicted = predictor.predict();
        row.mmPerPx = row.predicted.mmPerPx;
        row.measured =
            measureShadow(images, CueGeometry{projector, setup.retinaRadiusMm, row.predicted.apexPx,
                                              apex, &work.eye, row.predicted.apexShadowPx});
        row.penumbraPxFormula = std::isfinite(row.predicted.penumbraPx)
                                    ? predictor.penumbraFormulaPx(row.predicted.penumbraEdgePx)
                                    : std::nan("");
        if (o.stereo) {
            // Each view read as the centre's: its renders measured, its geometry predicted.
            StereoCue cue;
            ShadowMeasurement measured[2];
            ShadowPrediction predicted[2];
            const StereoView views[2] = {StereoView::Left, StereoView::Right};
            for (int v = 0; v < 2; ++v) {
                const PixelProjector eye(renderer.camera(0.0, views[v]), o.width, o.height,
                                         renderer.lens(0.0));
                const ShadowPredictor eyePredictor(setup, work, mesh, eye);
                predicted[v] = eyePredictor.predict();
                measured[v] =
                    measureShadow(renderImages(views[v]),
                                  CueGeometry{eye, setup.retinaRadiusMm, predicted[v].apexPx, apex,
                                              &work.eye, predicted[v].apexShadowPx});
            }
            const double nan = std::nan("");
            const bool ok = measured[0].ok && measured[1].ok;
            cue.tipMeasured = ok ? measured[0].tipEndPx.x() - measured[1].tipEndPx.x() : nan;
            cue.shadowMeasured =
                ok ? measured[0].shadowTipPx.x() - measured[1].shadowTipPx.x() : nan;
            cue.tipPredicted = predicted[0].tipEndPx.x() - predicted[1].tipEndPx.x();
            cue.shadowPredicted = predicted[0].shadowTipPx.x() - predicted[1].shadowTipPx.x();
            cue.apexPredicted = predicted[0].apexPx.x() - predicted[1].apexPx.x();
            row.stereo = cue;
        }
        writeImage(o.outDir / "renders" / configName(c.index, "png"), images.full);
        writeTextAtomically(o.outDir / "rows" / configName(c.index, "json"),
                            toJson(row).dump(1) + "\n");
    }
}

int rowsWritten(const std::vector<StudyConfig>& todo, const StudyOptions& o) {
    int done = 0;
    std::error_code ec;
    for (const StudyConfig& c : todo)
        done += fs::exists(o.outDir / "rows" / configName(c.index, "json"), ec) ? 1 : 0;
    return done;
}

// --- Outputs -------------------------------------------------------------------------------------

std::string paramLabel(StudyParam p) {
    const StudyParamInfo& info = studyParamInfo(p);
    return std::string(info.name) + (info.unit[0] ? std::string(" (") + info.unit + ")" : "");
}

std::string valueText(StudyParam p, double v) {
    char buf[64];
    const StudyParamInfo& info = studyParamInfo(p);
    std::snprintf(buf, sizeof buf, "%s=%g%s%s", info.name, v, info.unit[0] ? " " : "", info.unit);
    return buf;
}

// Rows grouped by the values of every swept parameter but the first: one line per group.
std::vector<std::pair<std::string, std::vector<const StudyRow*>>> lineGroups(
    const std::vector<StudyRow>& rows, const std::vector<Sweep>& sweeps) {
    std::vector<std::pair<std::string, std::vector<const StudyRow*>>> groups;
    for (const StudyRow& r : rows) {
        std::string label;
        for (std::size_t s = 1; s < sweeps.size(); ++s)
            label += (label.empty() ? "" : ", ") +
                     valueText(sweeps[s].param, at(r.config.values, sweeps[s].param));
        auto it = std::find_if(groups.begin(), groups.end(),
                               [&](const auto& g) { return g.first == label; });
        if (it == groups.end()) {
            groups.push_back({label, {}});
            it = groups.end() - 1;
        }
        it->second.push_back(&r);
    }
    return groups;
}

cv::Mat studyPlot(const std::vector<StudyRow>& rows, const std::vector<Sweep>& sweeps) {
    const StudyParam xParam = sweeps.empty() ? StudyParam::TipHeight : sweeps.front().param;
    PlotPanel gap{"Gap between the tip and the tip of its shadow",
                  paramLabel(xParam),
                  "gap on the retina (mm)",
                  {}};
    PlotPanel pen{"Penumbra (10-90 % across the shadow's edge)",
                  paramLabel(xParam),
                  "penumbra width (px)",
                  {}};
    // The two depth cues in one unit: the shadow's gap and the stereo disparity of the tip
    // relative to its shadow's tip (the disparity the tip's height adds), both in pixels.
    PlotPanel cues{"Depth cues: shadow gap and stereo disparity (tip - shadow's tip)",
                   paramLabel(xParam),
                   "px",
                   {}};
    const bool stereo = std::any_of(rows.begin(), rows.end(),
                                    [](const StudyRow& r) { return r.stereo.has_value(); });
    const auto groups = lineGroups(rows, sweeps);
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const std::string suffix = groups[g].first.empty() ? "" : ", " + groups[g].first;
        PlotSeries gm{"measured" + suffix, {}, {}, seriesColour(int(g)), false, true};
        PlotSeries gp{"predicted" + suffix, {}, {}, seriesColour(int(g)), true, true};
        PlotSeries pm = gm, pp = gp;
        PlotSeries sgm{"shadow gap, measured" + suffix, {},    {},
                       seriesColour(2 * int(g)),        false, true};
        PlotSeries sgp{"shadow gap, predicted" + suffix, {},   {},
                       seriesColour(2 * int(g)),         true, true};
        PlotSeries dm{"disparity, measured" + suffix, {},    {},
                      seriesColour(2 * int(g) + 1),   false, true};
        PlotSeries dp{"disparity, predicted" + suffix, {},   {},
                      seriesColour(2 * int(g) + 1),    true, true};
        for (const StudyRow* r : groups[g].second) {
            const double x = at(r->config.values, xParam);
            const bool ok = r->measured.ok;
            gm.x.push_back(x), gm.y.push_back(ok ? r->measured.gapMm : NAN);
            gp.x.push_back(x), gp.y.push_back(r->predicted.gapMm);
            pm.x.push_back(x), pm.y.push_back(ok ? r->measured.penumbraPx : NAN);
            pp.x.push_back(x), pp.y.push_back(r->predicted.penumbraPx);
            if (!r->stereo) continue;
            const StereoCue& st = *r->stereo;
            sgm.x.push_back(x), sgm.y.push_back(ok ? r->measured.gapPx : NAN);
            sgp.x.push_back(x), sgp.y.push_back(r->predicted.gapPx);
            dm.x.push_back(x), dm.y.push_back(std::abs(st.tipMeasured - st.shadowMeasured));
            dp.x.push_back(x), dp.y.push_back(std::abs(st.tipPredicted - st.shadowPredicted));
        }
        gap.series.push_back(gm), gap.series.push_back(gp);
        pen.series.push_back(pm), pen.series.push_back(pp);
        for (const PlotSeries* series : {&sgm, &sgp, &dm, &dp}) cues.series.push_back(*series);
    }
    std::vector<cv::Mat> panels{drawLinePlot(gap, 640, 480), drawLinePlot(pen, 640, 480)};
    if (stereo) panels.push_back(drawLinePlot(cues, 640, 480));
    return sideBySide(panels);
}

cv::Mat markedTile(const fs::path& renderFile, const StudyRow& row) {
    cv::Mat rgba = readImageRgba(renderFile);
    cv::Mat img;
    cv::cvtColor(rgba, img, cv::COLOR_RGBA2BGR);
    const ShadowMeasurement& m = row.measured;
    const ShadowPrediction& p = row.predicted;
    auto pt = [](const Eigen::Vector2d& v) { return cv::Point2d(v.x(), v.y()); };
    const cv::Scalar green(60, 220, 60), yellow(0, 230, 255), cyan(255, 255, 0),
        orange(0, 140, 255);
    if (std::isfinite(p.gapPx)) {
        cv::drawMarker(img, cv::Point(pt(p.tipPx)), cyan, cv::MARKER_CROSS, 9, 1);
        cv::drawMarker(img, cv::Point(pt(p.shadowTipPx)), cyan, cv::MARKER_CROSS, 9, 1);
    }
    if (m.ok) {
        cv::line(img, cv::Point(pt(m.tipPx)), cv::Point(pt(m.shadowTipPx)), yellow, 1, cv::LINE_AA);
        cv::circle(img, cv::Point(pt(m.tipPx)), 4, green, 1, cv::LINE_AA);
        cv::circle(img, cv::Point(pt(m.shadowTipPx)), 4, yellow, 1, cv::LINE_AA);
        const Eigen::Vector2d a = m.sectionCentre - m.sectionHalfLengthPx * m.sectionOutward;
        const Eigen::Vector2d b = m.sectionCentre + m.sectionHalfLengthPx * m.sectionOutward;
        cv::line(img, cv::Point(pt(a)), cv::Point(pt(b)), orange, 1, cv::LINE_AA);
        cv::circle(img, cv::Point(pt(m.edge10)), 2, orange, cv::FILLED);
        cv::circle(img, cv::Point(pt(m.edge90)), 2, orange, cv::FILLED);
    }
    // A window around the tip and its shadow, half the image in each direction.
    const Eigen::Vector2d c =
        m.ok ? 0.5 * (m.tipPx + m.shadowTipPx) : 0.5 * (p.apexPx + p.apexShadowPx);
    const int w = img.cols / 2, h = img.rows / 2;
    const int x = std::clamp(int(c.x()) - w / 2, 0, img.cols - w);
    const int y = std::clamp(int(c.y()) - h / 2, 0, img.rows - h);
    return img(cv::Rect(x, y, w, h)).clone();
}

void writeBgr(const fs::path& file, const cv::Mat& bgr) {
    cv::Mat rgba;
    cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
    writeImage(file, rgba);
}

void writeOutputs(const StudyOptions& o, const StudySetup& setup, const std::vector<Sweep>& sweeps,
                  const std::vector<StudyRow>& rows) {
    std::string csv = csvHeader() + "\n";
    for (const StudyRow& r : rows) csv += csvLine(r) + "\n";
    writeTextAtomically(o.outDir / "study.csv", csv);
    writeBgr(o.outDir / "study.png", studyPlot(rows, sweeps));

    std::vector<cv::Mat> tiles;
    std::vector<std::vector<std::string>> captions;
    for (const StudyRow& r : rows) {
        tiles.push_back(markedTile(o.outDir / "renders" / configName(r.config.index, "png"), r));
        std::string params;
        for (const Sweep& s : sweeps)
            params +=
                (params.empty() ? "" : " ") + valueText(s.param, at(r.config.values, s.param));
        char l2[160], l3[160];
        if (r.measured.ok) {
            std::snprintf(l2, sizeof l2, "gap %.1f px (pred %.1f) %.3f mm", r.measured.gapPx,
                          r.predicted.gapPx, r.measured.gapMm);
            std::snprintf(l3, sizeof l3, "penumbra %.1f px (pred %.1f), contrast %.2f",
                          r.measured.penumbraPx, r.predicted.penumbraPx, r.measured.contrast);
        } else {
            std::snprintf(l2, sizeof l2, "not measured: %s", r.measured.failure.c_str());
            std::snprintf(l3, sizeof l3, "predicted gap %.1f px", r.predicted.gapPx);
        }
        captions.push_back({"#" + std::to_string(r.config.index) + " " + params, l2, l3});
    }
    cv::Mat sheet = contactSheet(tiles, captions, 5, cv::Size(320, 240));
    {
        // Key to the marks.
        cv::Mat key(22, sheet.cols, CV_8UC3, cv::Scalar(255, 255, 255));
        cv::putText(
            key,
            "o green: instrument tip, o yellow: shadow tip (measured closest pair); + cyan: "
            "predicted; orange: penumbra cross-section, 10/90 % points",
            cv::Point(6, 15), cv::FONT_HERSHEY_SIMPLEX, 0.38, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        cv::vconcat(key, sheet, sheet);
    }
    writeBgr(o.outDir / "contact_sheet.png", sheet);

    nlohmann::json sweepJson = nlohmann::json::array();
    for (const Sweep& s : sweeps)
        sweepJson.push_back(
            {{"parameter", studyParamInfo(s.param).name}, {"text", s.text}, {"values", s.values}});
    nlohmann::json defaults;
    for (int p = 0; p < kStudyParamCount; ++p)
        defaults[studyParamInfo(StudyParam(p)).name] = setup.defaults[std::size_t(p)];
    nlohmann::json rowsJson = nlohmann::json::array();
    for (const StudyRow& r : rows) rowsJson.push_back(toJson(r));
    const nlohmann::json summary{
        {"scene", o.sceneFile.string()},
        {"width", o.width},
        {"height", o.height},
        {"configurations", rows.size()},
        {"sweeps", sweepJson},
        {"defaults", defaults},
        {"checks", studyChecks(rows, sweeps)},
        {"outputs", {"study.csv", "study.png", "contact_sheet.png", "renders/", "rows/"}},
        {"rows", rowsJson}};
    writeTextAtomically(o.outDir / "summary.json", summary.dump(2) + "\n");
}

// Everything the study needs from the command line and the scene, checked before anything
// renders.
struct StudyPlan {
    StudyOptions options;
    StudySetup setup;
    int jobs = 1;
    std::vector<Sweep> sweeps;
    std::vector<StudyConfig> configs;
    std::string size;  // "WxH"
};

// Parses `args` (without the worker option) into `plan`; false when --help was asked for.
bool parseStudy(const Args& args, StudyPlan& plan) {
    ArgParser p("vitreo shadow-study",
                "Sweep scene parameters and measure the shadow depth cue (the gap between the "
                "vitrector's tip and\nthe tip of its shadow, the penumbra, the contrast) in "
                "renders, against geometry's prediction.\nWrites DIR/study.csv, DIR/study.png, "
                "DIR/contact_sheet.png, DIR/summary.json, DIR/renders/ and DIR/rows/.");
    p.positional("SCENE", "study scene (default: scenes/shadow_study.json)", false)
        .option({"--sweep"}, "NAME=FROM:TO:STEP",
                "sweep a parameter (also NAME=V1,V2,... or NAME=V); repeat for a grid, the first "
                "varying fastest",
                std::nullopt, true)
        .option({"-o", "--output"}, "DIR", "output folder", "shadow-study")
        .option({"--size"}, "WxH", "image size (default: the scene's render.width x height)")
        .option({"-j", "--jobs"}, "N", "worker processes rendering configurations in parallel", "1")
        .option({"--gl"}, "osmesa|egl", "OpenGL backend (default: the scene's render.gl)")
        .option(
            {"--max-memory"}, "SIZE",
            "memory the command may plan to use (4G, 512M, ...); inputs estimated to need more are "
            "refused before allocating (default: 3/4 of physical memory)")
        .flag({"--stereo"},
              "also render the microscope's left and right views (the scene's camera "
              "stereo_base_mm,\nworking_distance_mm) and measure the disparity of the tip and "
              "of its shadow's tip")
        .flag({"--quiet"}, "print nothing but errors")
        .epilog(
            "parameters: tip_height (mm above the posterior pole), lamp_distance (mm from "
            "the lamp to its aim\non the retina), lamp_angle (deg off the retina's normal), "
            "cone_angle (deg, full), source_size\n(mm, lamp diameter), gauge (needle gauge "
            "18-30), density (scale of the gel's extinction).\n\nexample:\n  vitreo "
            "shadow-study --sweep tip_height=0:5:0.5 --sweep source_size=0.2,0.8 -o study "
            "--jobs 2");
    if (!p.parse(args)) return false;
    if (p.has("--max-memory")) setMemoryBudget(parseMemorySize(p.get("--max-memory")));

    StudyOptions& o = plan.options;
    o.sceneFile = p.has("SCENE") ? fs::path(p.get("SCENE"))
                                 : defaultScenePath().parent_path() / "shadow_study.json";
    Scene scene = loadScene(o.sceneFile);
    o.width = scene.render.width, o.height = scene.render.height;
    if (p.has("--size")) std::tie(o.width, o.height) = ArgParser::toSize(p.get("--size"), "--size");
    o.backend = render::parseGlBackend(p.has("--gl") ? p.get("--gl") : scene.render.gl);
    o.outDir = p.get("-o");
    o.quiet = p.has("--quiet");
    o.stereo = p.has("--stereo");
    plan.jobs = int(p.getInt("--jobs", 1, 64));
    plan.setup = makeStudySetup(std::move(scene));
    for (const std::string& s : p.getAll("--sweep")) plan.sweeps.push_back(parseSweep(s));
    plan.configs = expandSweeps(plan.setup, plan.sweeps);
    // Every configuration is checked before anything renders.
    for (const StudyConfig& c : plan.configs) validateConfig(plan.setup, c, o.width, o.height);
    char size[32];
    std::snprintf(size, sizeof size, "%dx%d", o.width, o.height);
    plan.size = size;
    // The scene's fingerprint: rows of an edited scene are redone.
    o.keyBase = std::to_string(fnv1a(readFileText(o.sceneFile))) + "|" + plan.size +
                (o.stereo ? "|stereo" : "");
    return true;
}

// A worker process: renders the configurations of the hidden option's list.
int runAsWorker(const StudyPlan& plan, const std::string& list) {
    const StudyOptions& o = plan.options;
    StudyRendering rendering(plan.setup, o);
    prepareOutputFolder(o.outDir / "rows");
    prepareOutputFolder(o.outDir / "renders");
    std::vector<StudyConfig> todo;
    for (int i : parseWorkerList(list, kWorkerOption, int(plan.configs.size())))
        todo.push_back(plan.configs[std::size_t(i)]);
    renderConfigs(plan.setup, rendering, todo, o);
    return interrupted() ? 130 : 0;
}

// The rows of every configuration, all rendered by now.
std::vector<StudyRow> readRows(const std::vector<StudyConfig>& configs, const StudyOptions& o) {
    std::vector<StudyRow> rows;
    for (const StudyConfig& c : configs) {
        const fs::path file = o.outDir / "rows" / configName(c.index, "json");
        auto row = readRow(file, rowKey(o, c));
        if (!row) throw IoError(file.string() + ": missing after rendering");
        rows.push_back(std::move(*row));
    }
    return rows;
}

}  // namespace

int runShadowStudy(const Args& allArgs) {
    Args args;
    const std::optional<std::string> workerList = takeWorkerOption(allArgs, kWorkerOption, args);
    StudyPlan plan;
    if (!parseStudy(args, plan)) return 0;
    const StudySetup& setup = plan.setup;
    const StudyOptions& o = plan.options;
    const std::vector<StudyConfig>& configs = plan.configs;
    installInterruptHandler();
    if (workerList) return runAsWorker(plan, *workerList);

    auto rendering = std::make_unique<StudyRendering>(setup, o);  // before anything is written
    prepareOutputFolder(o.outDir);
    prepareOutputFolder(o.outDir / "rows");
    prepareOutputFolder(o.outDir / "renders");
    for (const fs::path& d : {o.outDir, o.outDir / "rows", o.outDir / "renders"})
        removeStaleTemporaries(d);
    std::vector<StudyConfig> todo;
    for (const StudyConfig& c : configs)
        if (!readRow(o.outDir / "rows" / configName(c.index, "json"), rowKey(o, c)))
            todo.push_back(c);
    if (!o.quiet)
        std::cerr << "vitreo shadow-study: " << o.sceneFile.string() << ", " << configs.size()
                  << " configurations (" << configs.size() - todo.size() << " done) at "
                  << plan.size << ", " << plan.jobs << " job" << (plan.jobs > 1 ? "s" : "")
                  << " -> " << o.outDir.string() << "/\n";
    const auto t0 = SteadyClock::now();
    const int workers = std::min<int>(plan.jobs, int(todo.size()));
    if (workers == 1) {
        renderConfigs(setup, *rendering, todo, o);
    } else if (workers > 1) {
        rendering.reset();  // each worker makes its own
        std::vector<int> items;
        for (const StudyConfig& c : todo) items.push_back(c.index);
        runWorkers(
            "shadow-study", args, kWorkerOption, items, workers,
            [&] { return rowsWritten(todo, o); }, o.quiet);
    }
    if (interrupted()) {
        std::cerr << "vitreo shadow-study: interrupted; the rows written are complete, rerun to "
                     "finish\n";
        return 130;
    }
    const std::vector<StudyRow> rows = readRows(configs, o);
    writeOutputs(o, setup, plan.sweeps, rows);
    const double seconds = msSince(t0) / 1000.0;
    if (!o.quiet) {
        int ok = 0;
        for (const StudyRow& r : rows) ok += r.measured.ok ? 1 : 0;
        std::fprintf(stderr,
                     "vitreo shadow-study: %zu configurations (%zu rendered in %.1f s), %d "
                     "measured; wrote %s/study.csv\n",
                     rows.size(), todo.size(), seconds, ok, o.outDir.string().c_str());
    }
    return 0;
}

}  // namespace vitreo
