// vitreo_bench_core: Enhanced ChainMail (radix queue vs binary heap) and Classic ChainMail on
// a 128^3 block of soft gel with a dozen stiff inclusions, one face grabbed and moved 30 voxels
// along x, then y, then z. Counters: moves_per_s (element-axis moves per second),
// bytes_per_element (lattice plus solver scratch), touched (elements moved per solve).
// queue_radix / queue_heap time the two queues alone on the first solve's operations.
#include <benchmark/benchmark.h>
#include "core/VdbGrids.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "core/ChainMail.h"
#include "core/GridImport.h"
#include "core/Lattice.h"

namespace {

using namespace vitreo::core;

constexpr int kN = 128;
constexpr float kGrab = 30.0f;

/// The scene: density 0.1 gel, density 1 inclusions; the ramp makes density 1 stiff.
const Lattice& sceneLattice() {
    static const std::unique_ptr<Lattice> lattice = [] {
        openvdb::initialize();
        auto grid = openvdb::FloatGrid::create(0.0f);
        auto acc = grid->getAccessor();
        std::mt19937 rng(7);
        std::uniform_real_distribution<float> pos(20.0f, kN - 20.0f), rad(6.0f, 11.0f);
        float sphere[12][4];
        for (auto& s : sphere) s[0] = pos(rng), s[1] = pos(rng), s[2] = pos(rng), s[3] = rad(rng);
        for (int i = 0; i < kN; ++i) {
            for (int j = 0; j < kN; ++j) {
                for (int k = 0; k < kN; ++k) {
                    float d = 0.1f;
                    for (const auto& s : sphere) {
                        const float dx = i - s[0], dy = j - s[1], dz = k - s[2];
                        if (dx * dx + dy * dy + dz * dz <= s[3] * s[3]) d = 1.0f;
                    }
                    acc.setValue({i, j, k}, d);
                }
            }
        }
        const Material soft = Material::isotropic(0.8f, 1.25f, 0.25f);
        const Material stiff = Material::isotropic(0.97f, 1.03f, 0.03f);
        // Ramp from stiff (softness 0) to soft (softness 1); density 1 -> stiff, 0.1 -> level
        // 0.9 of the ramp.
        const MaterialTable table = MaterialTable::linearRamp(stiff, soft, 256);
        return std::make_unique<Lattice>(latticeFromGrid(*grid, table));
    }();
    return *lattice;
}

std::vector<uint32_t> grabbedFace(const Lattice& l) {
    std::vector<uint32_t> face;
    for (int j = 0; j < kN; ++j)
        for (int k = 0; k < kN; ++k) face.push_back(static_cast<uint32_t>(l.find({0, j, k})));
    return face;
}

std::vector<Sponsor> moved(const Lattice& l, const std::vector<uint32_t>& face, const Vec3f& by) {
    std::vector<Sponsor> s(face.size());
    for (size_t i = 0; i < face.size(); ++i) {
        const Vec3f p = l.position(face[i]);
        s[i] = {face[i], {p[0] + by[0], p[1] + by[1], p[2] + by[2]}};
    }
    return s;
}

/// The workload: the face moved 30 voxels along x, then y, then z (three solves, each from
/// the state the previous one left), on one core.
void runInTurn(benchmark::State& state, Order order) {
    Lattice lattice = sceneLattice();
    const std::vector<uint32_t> face = grabbedFace(lattice);
    ChainMailSolver solver({.order = order, .parallelAxes = false});
    uint64_t moves = 0, touched = 0, solves = 0, pushes = 0, peak = 0, exactAxes = 0;
    uint32_t maxMoves = 0;
    for (auto _ : state) {
        state.PauseTiming();
        lattice.resetPositions();
        state.ResumeTiming();
        for (int axis = 0; axis < 3; ++axis) {
            Vec3f by{0, 0, 0};
            by[axis] = kGrab;
            const SolveStats s = solver.solve(lattice, moved(lattice, face, by));
            moves += s.totalMoves();
            touched += s.elementsTouched;
            ++solves;
            for (int c = 0; c < 3; ++c) {
                exactAxes += s.exactStart[c];
                maxMoves = std::max(maxMoves, s.maxMovesPerElement[c]);
                pushes += s.pushes[c];
                peak = std::max(peak, s.peakQueue[c]);
            }
        }
    }
    state.counters["moves_per_s"] = benchmark::Counter(double(moves), benchmark::Counter::kIsRate);
    state.counters["bytes_per_element"] =
        double(lattice.bytesUsed() + solver.scratchBytes()) / double(lattice.size());
    state.counters["elements"] = double(lattice.size());
    state.counters["touched_per_solve"] = double(touched) / double(solves);
    state.counters["moves_per_solve"] = double(moves) / double(solves);
    state.counters["max_moves_per_element"] = maxMoves;
    state.counters["pushes_per_move"] = double(pushes) / double(moves);
    state.counters["peak_queue"] = double(peak);
    state.counters["violated_links"] = double(checkLinks(lattice).violated);
    // Axis solves from an exact start (moved neighbours skipped; see AxisProblem::exactStart).
    state.counters["exact_start"] = double(exactAxes) / double(3 * solves);
}

void enhanced(benchmark::State& s) {
    runInTurn(s, Order::Enhanced);
}
void enhanced_heap(benchmark::State& s) {
    runInTurn(s, Order::EnhancedHeap);
}
void classic(benchmark::State& s) {
    runInTurn(s, Order::Classic);
}

/// All three axes at once: the face moved (30, 30, 30); the axes solved one after another
/// (serial) or concurrently (parallel: on two cores, two axes side by side, then the third
/// split between both threads). Same result bit for bit; split_solves counts the split axes,
/// max_moves_per_element the elements a split half moved again.
void runThreeAxes(benchmark::State& state, bool parallel) {
    Lattice lattice = sceneLattice();
    const std::vector<uint32_t> face = grabbedFace(lattice);
    ChainMailSolver solver({.order = Order::Enhanced, .parallelAxes = parallel});
    uint64_t moves = 0, touched = 0, solves = 0;
    uint32_t maxMoves = 0;
    for (auto _ : state) {
        state.PauseTiming();
        lattice.resetPositions();
        const std::vector<Sponsor> sponsors = moved(lattice, face, {kGrab, kGrab, kGrab});
        state.ResumeTiming();
        const SolveStats s = solver.solve(lattice, sponsors);
        moves += s.totalMoves();
        touched += s.elementsTouched;
        ++solves;
        for (int c = 0; c < 3; ++c) maxMoves = std::max(maxMoves, s.maxMovesPerElement[c]);
    }
    state.counters["max_moves_per_element"] = maxMoves;
    state.counters["moves_per_s"] = benchmark::Counter(double(moves), benchmark::Counter::kIsRate);
    state.counters["bytes_per_element"] =
        double(lattice.bytesUsed() + solver.scratchBytes()) / double(lattice.size());
    state.counters["touched_per_solve"] = double(touched) / double(solves);
    state.counters["moves_per_solve"] = double(moves) / double(solves);
    // Split axes left to one thread after all (the sponsors' visit found moves both ways).
    state.counters["split_retries"] = double(solver.splitRetries());
    state.counters["split_solves"] = double(solver.splitSolves());
    // Where the timings moved the cut (block layers from the sponsors' median).
    state.counters["split_cut_shift"] = double(solver.splitCutShift());
}

void enhanced_3axis_serial(benchmark::State& s) {
    runThreeAxes(s, false);
}
void enhanced_3axis_parallel(benchmark::State& s) {
    runThreeAxes(s, true);
}

/// The queues alone: the operation sequence (pushes and pops) of the `enhanced` workload's
/// first solve (the face moved 30 voxels along x), recorded once and replayed into an empty
/// queue. Keys and pop order are the solve's own; no lattice memory is touched.
const std::vector<uint64_t>& firstSolveQueueTrace() {
    static const std::vector<uint64_t> trace = [] {
        Lattice lattice = sceneLattice();
        const std::vector<uint32_t> face = grabbedFace(lattice);
        const std::vector<Sponsor> sponsors = moved(lattice, face, {kGrab, 0, 0});
        std::vector<uint32_t> ids;
        std::vector<float> targets;
        for (const Sponsor& s : sponsors) {
            ids.push_back(s.element);
            targets.push_back(s.target[0]);
        }
        const std::vector<HalfLimits> limits = halfLimitsForAxis(lattice.materials(), 0);
        AxisProblem p;
        p.axis = 0;
        p.count = lattice.size();
        p.neighbours = lattice.neighbours();
        p.material = lattice.materialIndices();
        p.limits = limits.data();
        p.pinned = lattice.pinnedElements();
        p.positions = lattice.positions(0);
        p.sponsors = ids;
        p.targets = targets;
        AxisScratch scratch;
        std::vector<uint64_t> ops;
        solveAxisTraced(p, scratch, ops);
        return ops;
    }();
    return trace;
}

template <class Queue>
void replayQueue(benchmark::State& state) {
    const std::vector<uint64_t>& trace = firstSolveQueueTrace();
    Queue queue;
    uint64_t pops = 0, checksum = 0;
    for (auto _ : state) {
        queue.clear();
        for (const uint64_t op : trace) {
            if (op == UINT64_MAX) {
                checksum += queue.pop();
                ++pops;
            } else {
                queue.push(static_cast<uint32_t>(op >> 32), static_cast<uint32_t>(op));
            }
        }
    }
    benchmark::DoNotOptimize(checksum);
    state.counters["pops_per_s"] = benchmark::Counter(double(pops), benchmark::Counter::kIsRate);
    state.counters["seconds_per_pop"] =
        benchmark::Counter(double(pops), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["operations"] = double(trace.size());
}

void queue_radix(benchmark::State& s) {
    replayQueue<detail::RadixQueue>(s);
}
void queue_heap(benchmark::State& s) {
    replayQueue<detail::HeapQueue>(s);
}

/// The paper's 2D case (Lattice::fromImage): a 1000 x 1000 gray image (a rigid diagonal "hair" in
/// soft surroundings), one element dragged (3, 1) pixels per frame for 30 frames; time per frame.
void image_1000_frame(benchmark::State& state) {
    constexpr int kW = 1000;
    std::vector<float> gray(size_t{kW} * kW, 1.0f);
    for (int i = 0; i < kW; ++i) {
        for (int w = -3; w <= 3; ++w) {
            const int y = std::clamp(i + w, 0, kW - 1);
            gray[size_t(y) * kW + i] = 0.0f;
        }
    }
    const MaterialTable ramp =
        MaterialTable::linearRamp(Material::rigid(), Material::isotropic(0.7f, 1.4f, 0.3f));
    Lattice lattice = Lattice::fromImage(gray, kW, kW, ramp);
    const uint32_t grabbed = static_cast<uint32_t>(lattice.find({700, 300, 0}));
    ChainMailSolver solver({.order = Order::Enhanced, .parallelAxes = false});
    uint64_t moves = 0, frames = 0;
    for (auto _ : state) {
        state.PauseTiming();
        lattice.resetPositions();
        state.ResumeTiming();
        for (int f = 1; f <= 30; ++f) {
            const Sponsor s{grabbed, {700.0f + 3.0f * f, 300.0f + 1.0f * f, 0.0f}};
            moves += solver.solve(lattice, std::span(&s, 1)).totalMoves();
            ++frames;
        }
    }
    state.counters["ms_per_frame"] = benchmark::Counter(
        double(frames), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
    state.counters["moves_per_frame"] = double(moves) / double(frames);
    state.counters["moves_per_s"] = benchmark::Counter(double(moves), benchmark::Counter::kIsRate);
}

}  // namespace

// One core: rates per CPU second of the benchmark thread (wall time is reported beside it).
BENCHMARK(enhanced)->Unit(benchmark::kMillisecond);
BENCHMARK(enhanced_heap)->Unit(benchmark::kMillisecond);
BENCHMARK(classic)->Unit(benchmark::kMillisecond);
BENCHMARK(queue_radix)->Unit(benchmark::kMillisecond);
BENCHMARK(queue_heap)->Unit(benchmark::kMillisecond);
// Several threads: wall time.
BENCHMARK(enhanced_3axis_serial)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(enhanced_3axis_parallel)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(image_1000_frame)->Unit(benchmark::kMillisecond);

// Google Benchmark's main, with each benchmark timed for at least 2 s unless the command line
// says otherwise (--benchmark_min_time): the default 0.5 s gives `enhanced_heap` a single
// iteration, too few to average out a stretch of other work on the same cores. The flag, not
// MinTime() per benchmark, keeps the names scripts read.
int main(int argc, char** argv) {
    std::vector<char*> args(argv, argv + argc);
    std::string minTime = "--benchmark_min_time=2";
    const bool given = std::any_of(args.begin() + 1, args.end(), [](const char* a) {
        return std::string_view(a).starts_with("--benchmark_min_time");
    });
    if (!given) args.insert(args.begin() + 1, minTime.data());
    int count = static_cast<int>(args.size());
    benchmark::Initialize(&count, args.data());
    if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
