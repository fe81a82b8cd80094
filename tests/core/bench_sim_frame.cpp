// sim_frame_default: whole frames of the default scene's vitrectomy loop (instruments' contact,
// suction and cuts, the Enhanced ChainMail solve, relaxation, the density export and the link
// count), frame after frame as `vitreo render` runs them: one iteration is one frame, the 48
// frames in order, then again from the rest state (its rebuild untimed). Counters: contact_ms,
// solve_ms, relax_ms and export_ms per frame, the parts of the frame's time.
#include <benchmark/benchmark.h>

#include <memory>

#include "tools/scene/Scene.h"
#include "tools/scene/Vitrectomy.h"

namespace {

void sim_frame_default(benchmark::State& state) {
    const vitreo::Scene scene = vitreo::loadScene(vitreo::defaultScenePath());
    auto sim = std::make_unique<vitreo::Vitrectomy>(scene);
    int frame = 0;
    double contact = 0, solve = 0, relax = 0, exported = 0;
    for (auto _ : state) {
        if (frame == scene.frames) {
            state.PauseTiming();
            sim = std::make_unique<vitreo::Vitrectomy>(scene);
            frame = 0;
            state.ResumeTiming();
        }
        const vitreo::FrameState s = sim->advanceTo(frame++);
        contact += s.contactMs, solve += s.solveMs, relax += s.relaxMs, exported += s.exportMs;
        benchmark::DoNotOptimize(s.elements);
    }
    const double n = double(state.iterations());
    state.counters["contact_ms"] = contact / n;
    state.counters["solve_ms"] = solve / n;
    state.counters["relax_ms"] = relax / n;
    state.counters["export_ms"] = exported / n;
}

}  // namespace

// 48 iterations: each frame of the sequence once.
BENCHMARK(sim_frame_default)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(48);
