// `vitreo dataset`: N frames of the study scene, each with parameters drawn from the --vary
// distributions (tools/labels/DatasetParams.h) by a stream seeded from --seed and the frame's
// number, rendered with their labels (tools/labels/FrameLabels.h); then DIR/dataset.json (each
// frame's files and drawn parameters) and DIR/annotations.json (COCO).
//
// Every frame is drawn and checked before anything is written. Frames are independent: --jobs N
// renders them in N worker processes (tools/commands/WorkerProcesses.h). A frame is done when
// its labels/frame_NNNN.json holds the dataset's key; a rerun renders only the others, and
// `vitreo farm --dataset` runs the same workers as a Slurm job array. The outputs depend on
// the seed and the frames only, not on --jobs or the machine's thread count.
#include <algorithm>
#include <cstdio>
#include <functional>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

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
#include "tools/labels/CocoAnnotations.h"
#include "tools/labels/DatasetParams.h"
#include "tools/labels/FrameLabels.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"
#include "tools/scene/VitreousField.h"

namespace vitreo {

namespace fs = std::filesystem;

// Named, not anonymous: the commands are compiled as one unity.
namespace dataset_command {

constexpr const char* kFrameWorkerOption = "--internal-worker-frames";
constexpr int kMaxFrames = 100000;  // each frame's draw is held until the end (about 1.5 KB)

std::string frameStem(int index) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "frame_%04d", index);
    return buf;
}

struct DatasetPlan {
    fs::path sceneFile, outDir;
    StudySetup setup;
    std::vector<Vary> varies;
    std::vector<DatasetFrame> frames;
    std::uint64_t seed = 0;
    int width = 0, height = 0, jobs = 1;
    render::GlBackend backend = render::GlBackend::OSMesa;
    LabelSettings labels;
    bool quiet = false;
    std::string key;  // what the frames' files depend on
};

fs::path labelsFile(const DatasetPlan& plan, int index) {
    return plan.outDir / "labels" / (frameStem(index) + ".json");
}

// Whether frame `index` is complete and of this dataset.
bool frameDone(const DatasetPlan& plan, int index) {
    std::error_code ec;
    const fs::path file = labelsFile(plan, index);
    if (!fs::exists(file, ec)) return false;
    try {
        return nlohmann::json::parse(readFileText(file))["scene"]["dataset_key"] == plan.key;
    } catch (const std::exception&) {
        return false;  // damaged: rendered again
    }
}

bool parseDataset(const Args& args, DatasetPlan& plan) {
    ArgParser p("vitreo dataset",
                "Render N frames of the study scene with parameters drawn from distributions, "
                "each with its\nlabels (as render --labels), into DIR/images/ and DIR/labels/, "
                "plus DIR/dataset.json (each\nframe's files and parameters) and "
                "DIR/annotations.json (COCO: boxes, RLE masks, tip keypoints).");
    p.positional("SCENE", "study scene (default: scenes/shadow_study.json)", false)
        .option({"--vary"}, "NAME=DIST",
                "draw a parameter per frame: uniform:A:B, normal:MEAN:SD or choice:V1,V2,..."
                " (others keep the scene's values)",
                std::nullopt, true)
        .option({"-n", "--frames"}, "N", "number of frames", "100")
        .option({"--seed"}, "S", "the draws' seed (same seed, same dataset)", "1")
        .option({"-o", "--output"}, "DIR", "output folder", "dataset")
        .option({"--size"}, "WxH", "image size (default: the scene's render.width x height)")
        .option({"-j", "--jobs"}, "N", "worker processes rendering frames in parallel", "1")
        .option({"--gl"}, "osmesa|egl", "OpenGL backend (default: the scene's render.gl)")
        .option({"--gel-threshold"}, "OPACITY",
                "the gel's opacity above which the mask marks it (default 0.5)")
        .option({"--max-memory"}, "SIZE",
                "memory the command may plan to use (4G, 512M, ...); default: 3/4 of physical "
                "memory")
        .flag({"--quiet"}, "print nothing but errors")
        .epilog("parameters: " + datasetParamNames() +
                "\n\nexample:\n  vitreo dataset --vary tip_height=uniform:0:4 --vary "
                "lamp_angle=normal:25:5 --vary gauge=choice:23,25,27\n      -n 1000 --seed 7 "
                "--size 320x240 -o data --jobs 2");
    if (!p.parse(args)) return false;
    if (p.has("--max-memory")) setMemoryBudget(parseMemorySize(p.get("--max-memory")));
    plan.sceneFile = p.has("SCENE") ? fs::path(p.get("SCENE"))
                                    : defaultScenePath().parent_path() / "shadow_study.json";
    Scene scene = loadScene(plan.sceneFile);
    plan.width = scene.render.width, plan.height = scene.render.height;
    if (p.has("--size"))
        std::tie(plan.width, plan.height) = ArgParser::toSize(p.get("--size"), "--size");
    plan.backend = render::parseGlBackend(p.has("--gl") ? p.get("--gl") : scene.render.gl);
    if (scene.projection == CameraProjection::WideAngle)
        throw UsageError(plan.sceneFile.string() +
                         ": /camera/projection: a dataset's labels need a perspective camera (K), "
                         "got wide_angle");
    plan.outDir = p.get("-o");
    plan.quiet = p.has("--quiet");
    plan.jobs = int(p.getInt("--jobs", 1, 64));
    plan.seed = std::uint64_t(p.getInt("--seed", 0, 9007199254740991L));
    if (p.has("--gel-threshold"))
        plan.labels.gelOpacityThreshold = p.getDouble("--gel-threshold", 0.0, 1.0);
    const int n = int(p.getInt("--frames", 1, kMaxFrames));
    plan.setup = makeStudySetup(std::move(scene));
    for (const std::string& v : p.getAll("--vary")) {
        plan.varies.push_back(parseVary(v));
        for (std::size_t k = 0; k + 1 < plan.varies.size(); ++k)
            if (plan.varies[k].name == plan.varies.back().name)
                throw UsageError("--vary " + plan.varies.back().name + ": given twice");
    }
    // Every frame is drawn and checked before anything renders.
    for (int i = 0; i < n; ++i)
        plan.frames.push_back(
            drawDatasetFrame(plan.setup, plan.varies, plan.seed, i, plan.width, plan.height));
    std::string key = std::to_string(fnv1a(readFileText(plan.sceneFile))) + "|" +
                      std::to_string(plan.width) + "x" + std::to_string(plan.height) + "|" +
                      std::to_string(plan.seed);
    for (const Vary& v : plan.varies) key += "|" + v.text;
    char threshold[32];
    std::snprintf(threshold, sizeof threshold, "|%.9g", plan.labels.gelOpacityThreshold);
    plan.key = std::to_string(fnv1a(key + threshold));
    return true;
}

// What rendering frames needs, made once: everything that can fail on bad input (the meshes,
// the fundus, the gel, the GL context) fails while it is made.
struct DatasetRendering {
    explicit DatasetRendering(const DatasetPlan& plan)
        : work(plan.setup.scene),
          renderer(work, plan.backend, plan.width, plan.height),
          restGel(buildVitreous(plan.setup.scene)) {}
    Scene work;  // the renderer reads each frame's scene through this reference
    SceneRenderer renderer;
    VitreousGrids restGel;  // the gel without opacities
};

// Renders `todo` in this process with one GL context: the eye rebuilt when the fundus
// changes, the gel when the opacities do.
void renderFrames(const DatasetPlan& plan, DatasetRendering& rendering,
                  const std::vector<int>& todo, const std::function<void(int)>& finished = {}) {
    Scene& work = rendering.work;
    SceneRenderer& renderer = rendering.renderer;
    const VitreousGrids& restGel = rendering.restGel;
    std::pair<std::uint32_t, double> fundus{work.eye.fundusSeed, work.eye.pigmentation};
    for (int index : todo) {
        if (interrupted()) return;
        const DatasetFrame& frame = plan.frames[std::size_t(index)];
        const auto t0 = SteadyClock::now();
        applyDatasetFrame(plan.setup, frame, work);
        if (std::make_pair(work.eye.fundusSeed, work.eye.pigmentation) != fundus) {
            renderer.updateEye();
            fundus = {work.eye.fundusSeed, work.eye.pigmentation};
        }
        renderer.updateGelOptics();
        VitreousGrids ownGel;
        if (!frame.opacities.empty()) ownGel = buildVitreous(work);
        const openvdb::FloatGrid* density =
            frame.values.at("density") > 0
                ? (frame.opacities.empty() ? restGel.density.get() : ownGel.density.get())
                : nullptr;
        const std::vector<PoseKey> poses = posesAt(work, 0.0);
        render::PixelLabels pixels;
        const render::Image image =
            renderer.renderFrame(density, poses, 0.0, false, StereoView::Centre, &pixels);
        const double renderMs = msSince(t0);
        const double labelMs = renderer.lastFrameStats().labelMs;
        const std::string stem = frameStem(index);
        auto t1 = SteadyClock::now();
        writeImage(plan.outDir / "images" / (stem + ".png"), image);
        const double imageWriteMs = msSince(t1);
        t1 = SteadyClock::now();
        writeLabelImages(plan.outDir / "labels", stem, pixels, plan.labels);
        nlohmann::json params = toJson(frame);
        params["dataset_key"] = plan.key;
        params["seed"] = plan.seed;
        const std::vector<LabelledView> views{
            {"", renderer.camera(0.0), plan.width, plan.height, std::move(pixels)}};
        const std::string labels =
            frameLabelsJson(work, poses, index, 0.0, views, params, plan.labels).dump(1) + "\n";
        const double labelWriteMs = msSince(t1);
        // Timings apart from the labels: they differ from run to run, the labels may not.
        writeTextAtomically(plan.outDir / "timings" / (stem + ".json"),
                            nlohmann::json{{"frame_ms", msSince(t0)},
                                           {"render_ms", renderMs},
                                           {"label_ms", labelMs},
                                           {"image_write_ms", imageWriteMs},
                                           {"label_write_ms", labelWriteMs}}
                                    .dump() +
                                "\n");
        writeTextAtomically(labelsFile(plan, index), labels);  // last: done
        if (finished) finished(index);
    }
}

// The output folders; `clean` also removes temporaries a killed run left (only the parent:
// workers run beside each other, and one's temporaries are another's files in progress).
void prepareFolders(const DatasetPlan& plan, bool clean) {
    for (const char* sub : {"", "images", "labels", "timings"}) {
        const fs::path d = *sub ? plan.outDir / sub : plan.outDir;
        prepareOutputFolder(d);
        if (clean) removeStaleTemporaries(d);
    }
}

// dataset.json, annotations.json and summary.json from the frames' files.
void writeDatasetFiles(const DatasetPlan& plan, double wallS, int rendered) {
    nlohmann::json frames = nlohmann::json::array();
    std::vector<CocoFrame> coco;
    std::vector<double> frameMs, renderMs, labelMs, labelWriteMs;
    for (const DatasetFrame& f : plan.frames) {
        const std::string stem = frameStem(f.index);
        const fs::path maskFile = plan.outDir / "labels" / (stem + "_mask.png");
        nlohmann::json labels = nlohmann::json::parse(readFileText(labelsFile(plan, f.index)));
        frames.push_back({{"index", f.index},
                          {"image", "images/" + stem + ".png"},
                          {"labels", "labels/" + stem + ".json"},
                          {"mask", "labels/" + stem + "_mask.png"},
                          {"shadow", "labels/" + stem + "_shadow.png"},
                          {"depth", "labels/" + stem + "_depth.exr"},
                          {"redraws", f.redraws},
                          {"parameters", toJson(f)}});
        coco.push_back({f.index + 1, "images/" + stem + ".png", std::move(labels),
                        decodeImageBytes(readFileBytes(maskFile), maskFile.string())});
        std::error_code ec;
        const fs::path timing = plan.outDir / "timings" / (stem + ".json");
        if (fs::exists(timing, ec)) {
            const nlohmann::json t = nlohmann::json::parse(readFileText(timing));
            frameMs.push_back(t["frame_ms"]), renderMs.push_back(t["render_ms"]);
            labelMs.push_back(t["label_ms"]);
            labelWriteMs.push_back(t.value("label_write_ms", 0.0));
        }
    }
    nlohmann::json varies = nlohmann::json::array();
    for (const Vary& v : plan.varies) varies.push_back(v.text);
    const nlohmann::json about{{"scene", plan.sceneFile.filename().string()},
                               {"seed", plan.seed},
                               {"frames", plan.frames.size()},
                               {"width", plan.width},
                               {"height", plan.height},
                               {"vary", varies},
                               {"gel_opacity_threshold", plan.labels.gelOpacityThreshold}};
    nlohmann::json dataset = about;
    dataset["frames"] = frames;
    dataset["frame_count"] = plan.frames.size();
    writeTextAtomically(plan.outDir / "dataset.json", dataset.dump(1) + "\n");
    // The masks as read back: COCO's instances come from the files a user gets.
    nlohmann::json info = about;
    info["description"] = "vitreo dataset";
    writeTextAtomically(plan.outDir / "annotations.json",
                        cocoAnnotations(coco, info).dump() + "\n");
    double total = 0, render = 0, label = 0, labelWrite = 0;
    for (double ms : frameMs) total += ms;
    for (double ms : renderMs) render += ms;
    for (double ms : labelMs) label += ms;
    for (double ms : labelWriteMs) labelWrite += ms;
    writeTextAtomically(
        plan.outDir / "summary.json",
        nlohmann::json{
            {"frames", plan.frames.size()},
            {"rendered_now", rendered},
            {"jobs", plan.jobs},
            {"wall_s", wallS},
            {"frames_per_s", rendered > 0 ? rendered / wallS : 0.0},
            {"median_frame_ms", median(frameMs)},
            {"median_render_ms", median(renderMs)},
            {"median_label_ms", median(labelMs)},
            {"median_label_write_ms", median(labelWriteMs)},
            // The label pass against the rest of the render.
            {"label_share_of_render", render > label ? label / (render - label) : 0.0},
            {"label_write_share_of_render", render > label ? labelWrite / (render - label) : 0.0},
            {"frame_ms_total", total}}
                .dump(2) +
            "\n");
}

}  // namespace dataset_command

int runDataset(const Args& allArgs) {
    using namespace dataset_command;
    Args args;
    const std::optional<std::string> workerList =
        takeWorkerOption(allArgs, kFrameWorkerOption, args);
    DatasetPlan plan;
    if (!parseDataset(args, plan)) return 0;
    installInterruptHandler();
    if (workerList) {
        DatasetRendering rendering(plan);
        prepareFolders(plan, false);
        renderFrames(plan, rendering,
                     parseWorkerList(*workerList, kFrameWorkerOption, int(plan.frames.size())));
        return interrupted() ? 130 : 0;
    }
    auto rendering = std::make_unique<DatasetRendering>(plan);  // before anything is written
    prepareFolders(plan, true);
    std::vector<int> todo;
    for (const DatasetFrame& f : plan.frames)
        if (!frameDone(plan, f.index)) todo.push_back(f.index);
    if (!plan.quiet)
        std::cerr << "vitreo dataset: " << plan.sceneFile.string() << ", " << plan.frames.size()
                  << " frames (" << plan.frames.size() - todo.size() << " done) at " << plan.width
                  << "x" << plan.height << ", seed " << plan.seed << ", " << plan.jobs << " job"
                  << (plan.jobs > 1 ? "s" : "") << " -> " << plan.outDir.string() << "/\n";
    const auto t0 = SteadyClock::now();
    const int workers = std::min<int>(plan.jobs, int(todo.size()));
    // Progress counts the frames' labels as they appear (each written last, atomically); the
    // check that they are this dataset's comes once, after the workers.
    auto done = [&] {
        int d = 0;
        std::error_code ec;
        for (int i : todo) d += fs::exists(labelsFile(plan, i), ec) ? 1 : 0;
        return d;
    };
    if (workers == 1) {
        Progress progress("dataset", int(todo.size()), plan.quiet);
        int count = 0;
        renderFrames(plan, *rendering, todo, [&](int) { progress.step(++count); });
        progress.finish();
    } else if (workers > 1) {
        rendering.reset();  // each worker makes its own
        runWorkers("dataset", args, kFrameWorkerOption, todo, workers, done, plan.quiet);
    }
    if (interrupted()) {
        std::cerr << "vitreo dataset: interrupted; the frames written are complete, rerun to "
                     "finish\n";
        return 130;
    }
    for (const DatasetFrame& f : plan.frames)
        if (!frameDone(plan, f.index))
            throw IoError(labelsFile(plan, f.index).string() + ": missing after rendering");
    const double wallS = msSince(t0) / 1e3;
    writeDatasetFiles(plan, wallS, int(todo.size()));
    if (!plan.quiet)
        std::fprintf(stderr, "vitreo dataset: %zu frames (%zu rendered in %.1f s); wrote %s/\n",
                     plan.frames.size(), todo.size(), wallS, plan.outDir.string().c_str());
    return 0;
}

}  // namespace vitreo
