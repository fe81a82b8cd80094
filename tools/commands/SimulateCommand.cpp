// `vitreo simulate`: a scene in, a cache of .vdb frames out, for `vitreo render --cache`.
#include <cstdio>
#include <iostream>

#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/commands/FrameRange.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/Cli.h"
#include "tools/common/MemoryBudget.h"
#include "tools/common/Progress.h"
#include "tools/scene/FrameCache.h"
#include "tools/scene/SceneInputs.h"
#include "tools/scene/Vitrectomy.h"

namespace vitreo {

namespace fs = std::filesystem;

int runSimulate(const Args& args) {
    ArgParser p("vitreo simulate",
                "Simulate a scene and write the cache CACHE/frame_0000.vdb ... (grids density, "
                "displacement,\nmaterial, torn; instrument poses and the frame's counts as "
                "metadata) for `vitreo render\n--cache CACHE`, and CACHE/summary.json with "
                "per-frame timings and counts.");
    p.positional("SCENE", "scene file")
        .option({"-o", "--output"}, "CACHE", "cache folder")
        .option({"--frames"}, "0:B", "simulate frames 0 to B (default: all)")
        .option(
            {"--max-memory"}, "SIZE",
            "memory the command may plan to use (4G, 512M, ...); inputs estimated to need more are "
            "refused before allocating (default: 3/4 of physical memory)")
        .flag({"--quiet"}, "print nothing but errors");
    if (!p.parse(args)) return 0;
    if (p.has("--max-memory")) setMemoryBudget(parseMemorySize(p.get("--max-memory")));
    if (!p.has("-o")) throw UsageError("vitreo simulate: missing -o CACHE");
    const Scene scene = loadScene(p.get("SCENE"));
    const auto [first, last] = frameRange(p, scene.frames);
    (void)first;
    const fs::path cache = p.get("-o");
    const bool quiet = p.has("--quiet");
    // Bad input fails here, before anything is written: the gel while the simulation is made,
    // the meshes and images that `render --cache` will read later.
    Vitrectomy sim(scene);
    checkSceneInputs(scene, false);
    prepareOutputFolder(cache);
    removeStaleTemporaries(cache);
    installInterruptHandler();
    writeCacheInfo(cache, CacheInfo{scene.file, scene.frames});
    Progress progress("simulate", last + 1, quiet);
    nlohmann::json frames = nlohmann::json::array();
    for (int f = 0; f <= last && !interrupted(); ++f) {
        const FrameState state = sim.advanceTo(f);
        writeCacheFrame(cache, state, sim.grids());
        frames.push_back(frameSummaryJson(state));
        char detail[64];
        std::snprintf(detail, sizeof detail, "sim %.0f ms", state.simMs);
        progress.step(f + 1, detail);
    }
    progress.finish();
    if (interrupted()) {
        std::cerr << "vitreo simulate: interrupted; re-run to finish\n";
        return 130;
    }
    const nlohmann::json summary{{"scene", scene.file.string()},
                                 {"title", scene.title},
                                 {"frames", frames},
                                 {"peak_rss_mb", peakRssMb()}};
    writeTextAtomically(cache / "summary.json", summary.dump(2) + "\n");
    return 0;
}

}  // namespace vitreo
