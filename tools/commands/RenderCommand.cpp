// `vitreo render`: a scene (or a `vitreo simulate` cache) in, a PNG or EXR sequence and
// summary.json out.

#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/commands/FrameRange.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/Cli.h"
#include "tools/common/MemoryBudget.h"
#include "tools/common/Progress.h"
#include "tools/common/Timing.h"
#include "tools/imaging/ImageFile.h"
#include "tools/scene/FrameCache.h"
#include "tools/scene/SceneRenderer.h"
#include "tools/scene/Vitrectomy.h"

namespace vitreo {

namespace fs = std::filesystem;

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

    // Everything that can fail on bad input (meshes, the lattice's memory, the GL context)
    // comes before the output folder is touched.
    SceneRenderer renderer(scene, backend, width, height);
    std::unique_ptr<Vitrectomy> sim;
    if (!cache) sim = std::make_unique<Vitrectomy>(scene);
    if (cache) checkCacheFrames(*cache, first, last);
    prepareOutputFolder(outDir);
    removeStaleTemporaries(outDir);
    installInterruptHandler();
    if (!quiet)
        std::cerr << "vitreo render: " << scene.file.string() << " frames " << first << ":" << last
                  << " at " << width << "x" << height << " -> " << outDir.string() << "/\n";
    Progress progress("render", last - first + 1, quiet);
    nlohmann::json frames = nlohmann::json::array();
    for (int f = first; f <= last && !interrupted(); ++f) {
        FrameState state;
        openvdb::FloatGrid::Ptr density;
        if (cache) {
            // sim_ms is the simulation's time as recorded in the cache.
            density = readCacheFrame(*cache, f, scene.instruments.size(), state);
        } else {
            state = sim->advanceTo(f);
            density = sim->density();
        }
        const auto t0 = SteadyClock::now();
        const std::string file = scene.outputPattern.fileName(f);
        render::Image image = renderer.renderFrame(density.get(), state.poses, state.timeS,
                                                   scene.outputPattern.linear());
        writeImage(outDir / file, image);
        const double renderMs = msSince(t0);
        nlohmann::json entry = frameSummaryJson(state);
        entry["file"] = file;
        entry["render_ms"] = renderMs;
        frames.push_back(std::move(entry));
        char detail[96];
        std::snprintf(detail, sizeof detail, "sim %.0f ms, render %.0f ms", state.simMs, renderMs);
        progress.step(f - first + 1, detail);
    }
    progress.finish();
    if (interrupted()) {
        std::cerr << "vitreo render: interrupted; the frames written are complete, re-run to "
                     "finish\n";
        return 130;
    }
    nlohmann::json summary{{"scene", scene.file.string()},
                           {"title", scene.title},
                           {"width", width},
                           {"height", height},
                           {"gl", render::toString(backend)},
                           {"source", cache ? "cache" : "simulation"},
                           {"frames", frames},
                           {"peak_rss_mb", peakRssMb()}};
    writeTextAtomically(p.has("--summary") ? fs::path(p.get("--summary")) : outDir / "summary.json",
                        summary.dump(2) + "\n");
    if (!quiet)
        std::cerr << "vitreo render: wrote " << frames.size() << " frames to " << outDir.string()
                  << "/\n";
    return 0;
}

}  // namespace vitreo
