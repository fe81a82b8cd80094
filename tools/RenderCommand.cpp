// `vitreo render` and `vitreo simulate`: a scene in, a PNG sequence (or a .vdb cache) out.
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "render/ImageIO.h"
#include "tools/AtomicFile.h"
#include "tools/Cli.h"
#include "tools/Commands.h"
#include "tools/Error.h"
#include "tools/FrameCache.h"
#include "tools/Progress.h"
#include "tools/SceneRenderer.h"
#include "tools/Vitrectomy.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

double peakRssMb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

double msSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

std::string framePath(const fs::path& dir, const std::string& pattern, int frame) {
    char name[512];
    std::snprintf(name, sizeof name, pattern.c_str(), frame);
    return (dir / name).string();
}

// Frame range [first, last] from --frames, checked against the scene's timeline.
std::pair<int, int> frameRange(const ArgParser& p, int frames) {
    if (!p.has("--frames")) return {0, frames - 1};
    auto range = ArgParser::toRange(p.get("--frames"), "--frames");
    if (range.second >= frames)
        throw UsageError("--frames " + p.get("--frames") +
                         ": the scene has frames 0:" + std::to_string(frames - 1));
    return range;
}

}  // namespace

int runRender(const Args& args) {
    ArgParser p("vitreo render",
                "Simulate and render a scene to a PNG sequence DIR/frame_0000.png ... (8-bit sRGB "
                "RGBA,\nalpha = opacity) plus DIR/summary.json with per-frame timings.");
    p.positional("SCENE", "scene file (default: the built-in scenes/default.json)", false)
        .option({"-o", "--output"}, "DIR", "output folder", "out")
        .option({"--frames"}, "A:B", "render frames A to B inclusive (Blender-style); default all")
        .option({"--size"}, "WxH", "image size (default: the scene's render.width x height)")
        .option({"--gl"}, "osmesa|egl", "OpenGL backend (default: the scene's render.gl)")
        .option({"--cache"}, "DIR",
                "render from a `vitreo simulate` cache instead of simulating (SCENE is then "
                "taken from the cache)")
        .option({"--summary"}, "FILE", "where to write the summary (default: DIR/summary.json)")
        .flag({"--quiet"}, "print nothing but errors");
    if (!p.parse(args)) return 0;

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
        const auto t0 = std::chrono::steady_clock::now();
        render::Image image = renderer.renderFrame(density.get(), state.poses, state.timeS);
        render::writeImage(framePath(outDir, scene.outputPattern, f), image);
        const double renderMs = msSince(t0);
        frames.push_back({{"frame", f},
                          {"file", fs::path(framePath(outDir, scene.outputPattern, f)).filename()},
                          {"sim_ms", state.simMs},
                          {"render_ms", renderMs},
                          {"elements", state.elements},
                          {"cut", state.cut},
                          {"sponsors", state.sponsors}});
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

int runSimulate(const Args& args) {
    ArgParser p("vitreo simulate",
                "Simulate a scene and write the cache CACHE/frame_0000.vdb ... (grids density, "
                "displacement,\nmaterial; instrument poses as metadata) for `vitreo render "
                "--cache CACHE`.");
    p.positional("SCENE", "scene file")
        .option({"-o", "--output"}, "CACHE", "cache folder")
        .option({"--frames"}, "0:B", "simulate frames 0 to B (default: all)")
        .flag({"--quiet"}, "print nothing but errors");
    if (!p.parse(args)) return 0;
    if (!p.has("-o")) throw UsageError("vitreo simulate: missing -o CACHE");
    const Scene scene = loadScene(p.get("SCENE"));
    const auto [first, last] = frameRange(p, scene.frames);
    (void)first;
    const fs::path cache = p.get("-o");
    const bool quiet = p.has("--quiet");
    Vitrectomy sim(scene);  // bad input fails here, before anything is written
    prepareOutputFolder(cache);
    removeStaleTemporaries(cache);
    installInterruptHandler();
    writeCacheInfo(cache, CacheInfo{scene.file, scene.frames});
    Progress progress("simulate", last + 1, quiet);
    for (int f = 0; f <= last && !interrupted(); ++f) {
        const FrameState state = sim.advanceTo(f);
        writeCacheFrame(cache, state, sim.grids());
        char detail[64];
        std::snprintf(detail, sizeof detail, "sim %.0f ms", state.simMs);
        progress.step(f + 1, detail);
    }
    progress.finish();
    if (interrupted()) {
        std::cerr << "vitreo simulate: interrupted; re-run to finish\n";
        return 130;
    }
    return 0;
}

}  // namespace vitreo
