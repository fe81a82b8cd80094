// `vitreo render`: a scene (or a `vitreo simulate` cache) in, a PNG or EXR sequence and
// summary.json out.

#include <chrono>
#include <cstdio>
#include <exception>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/commands/FrameRange.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/BoundedQueue.h"
#include "tools/common/Cli.h"
#include "tools/common/MemoryBudget.h"
#include "tools/common/Progress.h"
#include "tools/common/Timing.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/StereoLayout.h"
#include "tools/imaging/VideoFile.h"
#include "tools/labels/FrameLabels.h"
#include "tools/scene/FrameCache.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

// A simulated frame on its way to the renderer.
struct SimulatedFrame {
    int index = 0;
    FrameState state;
    openvdb::FloatGrid::Ptr density;
};

// A rendered frame on its way to the files: one image, or the stereo pair's two; with
// --labels, its views' labels and frame_NNNN.json.
struct RenderedFrame {
    std::size_t slot = 0;  // its entry in the summary
    std::vector<std::string> files;
    std::vector<render::Image> images;
    std::string stem;  // frame_0000
    std::vector<LabelledView> labels;
    nlohmann::json labelJson;
};

std::string labelStem(const std::string& stem, const LabelledView& view) {
    return view.name.empty() ? stem : stem + "_" + view.name;
}

// frame_0000.png -> frame_0000_left.png: the view's name before the extension.
std::string viewFileName(const std::string& file, const char* view) {
    const std::size_t dot = file.rfind('.');
    return file.substr(0, dot) + "_" + view + file.substr(dot);
}

}  // namespace

int runRender(const Args& args) {
    ArgParser p("vitreo render",
                "Simulate and render a scene to a PNG sequence DIR/frame_0000.png ... (8-bit sRGB "
                "RGBA,\nalpha = opacity; linear float RGBA for an .exr output/pattern) plus "
                "DIR/summary.json\nwith per-frame timings.");
    p.positional("SCENE", "scene file (default: the built-in scenes/default.json)", false)
        .option({"-o", "--output"}, "DIR", "output folder", "out")
        .option({"--frames"}, "A:B", "render frames A to B inclusive (Blender-style); default all")
        .option({"--size"}, "WxH", "image size (default: the scene's render.width x height)")
        .option({"--gl"}, "osmesa|egl", "OpenGL backend (default: the scene's render.gl)")
        .option({"--cache"}, "DIR",
                "render from a `vitreo simulate` cache instead of simulating (SCENE is then "
                "taken from the cache)")
        .option({"--summary"}, "FILE", "where to write the summary (default: DIR/summary.json)")
        .option(
            {"--max-memory"}, "SIZE",
            "memory the command may plan to use (4G, 512M, ...); inputs estimated to need more are "
            "refused before allocating (default: 3/4 of physical memory)")
        .option({"--video"}, "FILE",
                "also encode the sequence as it renders: FILE.mp4 or .mkv (H.264) or .webm (VP9), "
                "at the scene's frame rate")
        .flag({"--no-png"}, "write no image files (with --video)")
        .flag({"--stereo"},
              "render the operating microscope's two views (the scene's camera "
              "stereo_base_mm and working_distance_mm): DIR/frame_0000_left.png and _right.png")
        .option({"--stereo-layout"}, "side-by-side|anaglyph",
                "with --stereo, one image per frame instead: the views side by side, or a "
                "red-cyan anaglyph")
        .flag({"--labels"},
              "also write each frame's ground truth to DIR/labels/: frame_0000.json (camera K and "
              "pose,\ninstruments' tips and their shadows' tips), frame_0000_mask.png (16-bit "
              "ids), _shadow.png\n(16-bit lamp visibility) and _depth.exr (depth in mm); see "
              "scenes/README.md")
        .option({"--gel-threshold"}, "OPACITY",
                "with --labels, the gel's opacity above which the mask marks it (default 0.5)")
        .flag({"--quiet"}, "print nothing but errors");
    if (!p.parse(args)) return 0;
    if (p.has("--max-memory")) setMemoryBudget(parseMemorySize(p.get("--max-memory")));

    Scene scene;
    std::optional<fs::path> cache;
    if (p.has("--cache")) {
        cache = fs::path(p.get("--cache"));
        const CacheInfo info = readCacheInfo(*cache);
        scene = loadScene(p.has("SCENE") ? fs::path(p.get("SCENE")) : info.scene);
    } else {
        scene = loadScene(p.has("SCENE") ? fs::path(p.get("SCENE")) : defaultScenePath());
    }
    const auto [first, last] = frameRange(p, scene.frames);
    int width = scene.render.width, height = scene.render.height;
    if (p.has("--size")) std::tie(width, height) = ArgParser::toSize(p.get("--size"), "--size");
    const render::GlBackend backend =
        render::parseGlBackend(p.has("--gl") ? p.get("--gl") : scene.render.gl);
    const fs::path outDir = p.get("-o");
    const bool quiet = p.has("--quiet");
    std::optional<fs::path> videoPath;
    if (p.has("--video")) {
        videoPath = fs::path(p.get("--video"));
        videoCodecFor(*videoPath);  // an unknown extension is refused before any work
    }
    const bool writePngs = !p.has("--no-png");
    if (!writePngs && !videoPath) throw UsageError("--no-png needs --video FILE");
    const bool stereo = p.has("--stereo");
    StereoLayout layout = StereoLayout::Pair;
    if (p.has("--stereo-layout")) {
        if (!stereo) throw UsageError("--stereo-layout needs --stereo");
        layout = parseStereoLayout(p.get("--stereo-layout"), "--stereo-layout");
    }
    if (stereo && layout == StereoLayout::Pair && videoPath)
        throw UsageError("--video with --stereo needs --stereo-layout (one image per frame)");
    const bool labels = p.has("--labels");
    LabelSettings labelSettings;
    if (p.has("--gel-threshold")) {
        if (!labels) throw UsageError("--gel-threshold needs --labels");
        labelSettings.gelOpacityThreshold = p.getDouble("--gel-threshold", 0.0, 1.0);
    }
    if (labels && scene.projection == CameraProjection::WideAngle)
        throw UsageError(scene.file.string() +
                         ": /camera/projection: --labels needs a perspective camera (K), got "
                         "wide_angle");
    const std::vector<StereoView> views =
        stereo ? std::vector{StereoView::Left, StereoView::Right} : std::vector{StereoView::Centre};

    // Everything that can fail on bad input (meshes, the lattice's memory, the GL context)
    // comes before the output folder is touched.
    SceneRenderer renderer(scene, backend, width, height);
    std::unique_ptr<Vitrectomy> sim;
    if (!cache) sim = std::make_unique<Vitrectomy>(scene);
    if (cache) checkCacheFrames(*cache, first, last);
    // The video's own folder, when it is not the output folder: it must exist already.
    std::optional<fs::path> videoDir;
    if (videoPath && videoPath->has_parent_path() && videoPath->parent_path() != outDir)
        videoDir = videoPath->parent_path();
    if (videoDir && !fs::is_directory(*videoDir))
        throw IoError(videoPath->string() + ": folder does not exist");
    prepareOutputFolder(outDir);
    removeStaleTemporaries(outDir);
    if (labels) {
        prepareOutputFolder(outDir / "labels");
        removeStaleTemporaries(outDir / "labels");
    }
    if (videoDir) removeStaleTemporaries(*videoDir);
    installInterruptHandler();
    if (!quiet)
        std::cerr << "vitreo render: " << scene.file.string() << " frames " << first << ":" << last
                  << " at " << width << "x" << height << " -> " << outDir.string() << "/\n";
    Progress progress("render", last - first + 1, quiet);
    std::unique_ptr<VideoFile> video;
    if (videoPath)
        video = std::make_unique<VideoFile>(
            *videoPath, cv::Size(layout == StereoLayout::SideBySide ? 2 * width : width, height),
            scene.fps);

    // Three stages overlap: frame N+1 simulates while frame N renders (here, on the GL
    // context's thread) and frame N-1 is encoded. Each stage takes the frames in order and
    // none shares state with another, so the files are the same as one after another.
    const auto tStart = SteadyClock::now();
    BoundedQueue<SimulatedFrame> simulated(1);
    BoundedQueue<RenderedFrame> rendered(2);
    std::exception_ptr simError, renderError, writeError;
    std::vector<double> writeMs(std::size_t(last - first + 1), 0.0);
    std::thread simulator([&] {
        try {
            for (int f = first; f <= last && !interrupted(); ++f) {
                SimulatedFrame s{f, {}, nullptr};
                if (cache) {
                    // sim_ms is the simulation's time as recorded in the cache.
                    s.density = readCacheFrame(*cache, f, scene.instruments.size(), s.state);
                } else {
                    s.state = sim->advanceTo(f);
                    s.density = sim->density();
                }
                if (!simulated.push(std::move(s))) break;
            }
        } catch (...) {
            simError = std::current_exception();
        }
        simulated.close();
    });
    std::thread writer([&] {
        try {
            while (std::optional<RenderedFrame> r = rendered.pop()) {
                const auto t0 = SteadyClock::now();
                for (std::size_t v = 0; v < r->images.size(); ++v)
                    if (writePngs) writeImage(outDir / r->files[v], r->images[v]);
                if (video) video->write(r->images.front());
                for (const LabelledView& v : r->labels)
                    writeLabelImages(outDir / "labels", labelStem(r->stem, v), v.pixels,
                                     labelSettings);
                if (labels)
                    writeTextAtomically(outDir / "labels" / (r->stem + ".json"),
                                        r->labelJson.dump(1) + "\n");
                writeMs[r->slot] = msSince(t0);
            }
        } catch (...) {
            writeError = std::current_exception();
            rendered.close();
            simulated.close();
        }
    });
    nlohmann::json frames = nlohmann::json::array();
    try {
        while (std::optional<SimulatedFrame> s = simulated.pop()) {
            if (interrupted()) break;
            const auto t0 = SteadyClock::now();
            const std::string file = scene.outputPattern.fileName(s->index);
            RenderedFrame out;
            double labelMs = 0;
            for (StereoView view : views) {
                render::PixelLabels pixels;
                out.images.push_back(renderer.renderFrame(
                    s->density.get(), s->state.poses, s->state.timeS, scene.outputPattern.linear(),
                    view, labels ? &pixels : nullptr));
                labelMs += renderer.lastFrameStats().labelMs;
                if (labels)
                    out.labels.push_back({view == StereoView::Left    ? "left"
                                          : view == StereoView::Right ? "right"
                                                                      : "",
                                          renderer.camera(s->state.timeS, view), width, height,
                                          std::move(pixels)});
            }
            out.stem = fs::path(file).stem().string();
            if (labels)
                out.labelJson =
                    frameLabelsJson(scene, s->state.poses, s->index, s->state.timeS, out.labels,
                                    nlohmann::json::object(), labelSettings);
            if (stereo && layout != StereoLayout::Pair) {
                out.images = {composeStereo(out.images[0], out.images[1], layout)};
                out.files = {file};
            } else if (stereo) {
                out.files = {viewFileName(file, "left"), viewFileName(file, "right")};
            } else {
                out.files = {file};
            }
            const double renderMs = msSince(t0);
            nlohmann::json entry = frameSummaryJson(s->state);
            if (writePngs && out.files.size() == 1) entry["file"] = out.files[0];
            if (writePngs && out.files.size() == 2)
                entry["files"] = {{"left", out.files[0]}, {"right", out.files[1]}};
            if (labels) {
                entry["labels"] = "labels/" + out.stem + ".json";
                entry["label_ms"] = labelMs;
            }
            entry["render_ms"] = renderMs;
            frames.push_back(std::move(entry));
            out.slot = frames.size() - 1;
            if (!rendered.push(std::move(out))) break;
            char detail[96];
            std::snprintf(detail, sizeof detail, "sim %.0f ms, render %.0f ms", s->state.simMs,
                          renderMs);
            progress.step(s->index - first + 1, detail);
        }
    } catch (...) {
        renderError = std::current_exception();
    }
    simulated.close();
    rendered.close();  // the writer still drains what was rendered
    simulator.join();
    writer.join();
    for (const std::exception_ptr& e : {simError, renderError, writeError})
        if (e) std::rethrow_exception(e);
    const double wallS = msSince(tStart) / 1e3;
    progress.finish();
    if (interrupted()) {
        std::cerr << "vitreo render: interrupted; the frames written are complete, re-run to "
                     "finish\n";
        return 130;  // an unfinished video is removed: it would not hold the sequence
    }
    if (video) video->finish();
    double simTotal = 0, renderTotal = 0, writeTotal = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        frames[i]["write_ms"] = writeMs[i];
        simTotal += frames[i]["sim_ms"].get<double>();
        renderTotal += frames[i]["render_ms"].get<double>();
        writeTotal += writeMs[i];
    }
    nlohmann::json summary{{"scene", scene.file.string()},
                           {"title", scene.title},
                           {"width", width},
                           {"height", height},
                           {"gl", render::toString(backend)},
                           {"source", cache ? "cache" : "simulation"},
                           {"frames", frames},
                           {"totals",
                            {{"frames", frames.size()},
                             {"wall_s", wallS},
                             {"sim_ms", simTotal},
                             {"render_ms", renderTotal},
                             {"write_ms", writeTotal}}},
                           {"peak_rss_mb", peakRssMb()}};
    if (videoPath) summary["video"] = videoPath->string();
    if (stereo)
        summary["stereo"] = {{"base_mm", scene.stereo.baseMm},
                             {"working_distance_mm", scene.stereo.workingDistanceMm},
                             {"layout", layout == StereoLayout::Pair       ? "pair"
                                        : layout == StereoLayout::Anaglyph ? "anaglyph"
                                                                           : "side-by-side"}};
    writeTextAtomically(p.has("--summary") ? fs::path(p.get("--summary")) : outDir / "summary.json",
                        summary.dump(2) + "\n");
    if (!quiet)
        std::cerr << "vitreo render: wrote " << frames.size() << " frames to " << outDir.string()
                  << "/\n";
    return 0;
}

}  // namespace vitreo
