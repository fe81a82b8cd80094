// `vitreo farm SCENE --slurm -o DIR`: runs a sequence (or a shadow-study sweep, or a dataset)
// on a Slurm cluster instead of a scheduler of our own. Three jobs:
//   1. simulate once into DIR/cache (shared storage),
//   2. a job array whose tasks each render a block of frames from the cache
//      (for a sweep: a block of configurations; for a dataset: of frames, without step 1),
//   3. a job depending on the array that checks the sequence is complete and writes
//      DIR/summary.json (for a sweep: merges the rows into study.csv and the plots; for a
//      dataset: writes dataset.json and annotations.json).
// Every task writes only complete files (temporary name, then rename), so a failed or
// preempted task can simply run again; the frames are byte-identical to a one-machine run.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/Cli.h"
#include "tools/common/ShellQuote.h"
#include "tools/labels/DatasetParams.h"
#include "tools/scene/FrameCache.h"
#include "tools/scene/SceneInputs.h"
#include "tools/scene/SceneJson.h"
#include "tools/studies/ShadowStudy.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

fs::path selfExe() {
    std::error_code ec;
    fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw IoError("/proc/self/exe: cannot find the vitreo program: " + ec.message());
    return p;
}

struct Job {
    std::string name;
    std::string script;
    std::optional<int> arrayTasks;
    // How it waits for the job before it: the array needs the cache (afterok); the final job
    // runs whatever happened (afterany), to report an incomplete sequence or finish a study.
    std::string dependencyType = "afterok";
};

std::string header(const std::string& name, const fs::path& dir, const std::string& partition,
                   bool array) {
    std::ostringstream s;
    s << "#!/bin/bash\n"
      << "#SBATCH --job-name=" << name << "\n"
      << "#SBATCH --output=" << (dir / "slurm" / "logs").string() << "/" << name
      << (array ? "_%A_%a.out" : "_%j.out") << "\n"
      << "#SBATCH --cpus-per-task=1\n";
    if (!partition.empty()) s << "#SBATCH --partition=" << partition << "\n";
    s << "set -euo pipefail\n"
      << "export MESA_SHADER_CACHE_DIR=" << shellQuote((dir / ".cache" / "mesa").string()) << "\n"
      << "export LP_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}\n";
    return s.str();
}

// Submits with sbatch and returns the job id (sbatch --parsable prints "ID" or "ID;cluster").
int submit(const fs::path& script, const std::string& partition, const std::string& dependency,
           std::optional<int> arrayTasks) {
    // `dependency` is "TYPE:ID" or empty.
    std::string cmd = "sbatch --parsable";
    if (!partition.empty()) cmd += " --partition=" + shellQuote(partition);
    if (!dependency.empty()) cmd += " --dependency=" + dependency;
    if (arrayTasks) cmd += " --array=0-" + std::to_string(*arrayTasks - 1);
    cmd += " " + shellQuote(script.string()) + " 2>&1";
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) throw IoError("sbatch: cannot run");
    std::string out;
    char buffer[512];
    while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
    const int status = pclose(pipe);
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    if (status != 0 || out.empty() || !std::isdigit(static_cast<unsigned char>(out[0])))
        throw IoError("sbatch " + script.string() + " failed: " + out);
    return std::stoi(out.substr(0, out.find(';')));
}

// The hidden final step of a sequence: every frame of the cache rendered, summaries merged.
int checkSequence(const fs::path& dir) {
    const CacheInfo info = readCacheInfo(dir / "cache");
    std::vector<std::string> missing;
    // The frames carry the scene's own output/pattern.
    const OutputPattern pattern = loadScene(info.scene).outputPattern;
    for (int f = 0; f < info.frames; ++f) {
        const std::string name = pattern.fileName(f);
        if (!fs::exists(dir / "frames" / name)) missing.push_back(name);
    }
    if (!missing.empty())
        throw IoError((dir / "frames").string() + ": sequence incomplete, missing " +
                      std::to_string(missing.size()) + " frames, first " + missing.front());
    nlohmann::json frames = nlohmann::json::array();
    double peak = 0;
    std::vector<fs::path> parts;
    for (const auto& e : fs::directory_iterator(dir / "parts")) parts.push_back(e.path());
    std::sort(parts.begin(), parts.end());
    for (const fs::path& part : parts) {
        const nlohmann::json j = parseJsonFile(part);
        for (const auto& f : j.at("frames")) frames.push_back(f);
        peak = std::max(peak, j.value("peak_rss_mb", 0.0));
    }
    std::sort(frames.begin(), frames.end(), [](const nlohmann::json& a, const nlohmann::json& b) {
        return a["frame"] < b["frame"];
    });
    nlohmann::json summary{{"scene", info.scene.string()},
                           {"source", "slurm"},
                           {"frames", frames},
                           {"complete", true},
                           {"tasks", parts.size()},
                           {"peak_rss_mb", peak}};
    writeTextAtomically(dir / "summary.json", summary.dump(2) + "\n");
    std::cout << "vitreo farm: " << info.frames << " frames complete in "
              << (dir / "frames").string() << "\n";
    return 0;
}

// What both kinds of farm run share: the program, the scene, the folder, the cluster.
struct FarmSetup {
    std::string exe;
    fs::path scenePath, dir;
    Scene scene;
    std::string partition;
    int tasks = 1;
    std::vector<std::string> sizeArgs;
};

// A sweep: one array task per block of configurations; the final job merges the rows (and
// renders any that a failed task left, so it also completes the study).
std::vector<Job> sweepJobs(const ArgParser& p, const FarmSetup& f) {
    std::vector<Job> jobs;
    std::vector<std::string> study{f.exe, "shadow-study", f.scenePath.string()};
    for (const std::string& s : p.getAll("--sweep")) study.insert(study.end(), {"--sweep", s});
    study.insert(study.end(), f.sizeArgs.begin(), f.sizeArgs.end());
    study.insert(study.end(), {"-o", f.dir.string(), "--quiet"});
    const StudySetup setup = makeStudySetup(f.scene);
    std::vector<Sweep> sweeps;
    for (const std::string& s : p.getAll("--sweep")) sweeps.push_back(parseSweep(s));
    const std::vector<StudyConfig> configs = expandSweeps(setup, sweeps);
    int width = f.scene.render.width, height = f.scene.render.height;
    if (p.has("--size")) std::tie(width, height) = ArgParser::toSize(p.get("--size"), "--size");
    for (const StudyConfig& c : configs) validateConfig(setup, c, width, height);
    const int n = std::min<int>(f.tasks, int(configs.size()));
    std::ostringstream lists;
    for (int t = 0; t < n; ++t) {
        std::string list;
        for (std::size_t c = std::size_t(t); c < configs.size(); c += std::size_t(n))
            list += (list.empty() ? "" : ",") + std::to_string(c);
        lists << " " << list;
    }
    std::ostringstream array;
    array << header("vitreo-study", f.dir, f.partition, true) << "LISTS=(" << lists.str() << " )\n"
          << "mkdir -p " << shellQuote((f.dir / "rows").string()) << " "
          << shellQuote((f.dir / "renders").string()) << "\n"
          << shellJoin(study) << " --internal-worker-configs "
          << "\"${LISTS[$SLURM_ARRAY_TASK_ID]}\"\n";
    std::ostringstream merge;
    merge << header("vitreo-study-merge", f.dir, f.partition, false) << shellJoin(study) << "\n";
    jobs.push_back({"study", array.str(), n});
    jobs.push_back({"merge", merge.str(), std::nullopt, "afterany"});
    return jobs;
}

// A dataset: one array task per block of frames (as vitreo dataset's workers); the final job
// writes dataset.json and annotations.json (and renders any frame a failed task left).
std::vector<Job> datasetJobs(const ArgParser& p, const FarmSetup& f) {
    std::vector<std::string> dataset{f.exe, "dataset", f.scenePath.string()};
    std::vector<Vary> varies;
    for (const std::string& v : p.getAll("--vary")) {
        dataset.insert(dataset.end(), {"--vary", v});
        varies.push_back(parseVary(v));
    }
    const int frames = int(p.getInt("-n", 1, 100000));
    const long seed = p.getInt("--seed", 0, 9007199254740991L);
    dataset.insert(dataset.end(), {"-n", std::to_string(frames), "--seed", std::to_string(seed)});
    dataset.insert(dataset.end(), f.sizeArgs.begin(), f.sizeArgs.end());
    dataset.insert(dataset.end(), {"-o", f.dir.string(), "--quiet"});
    // Every frame drawn and checked here, as the command itself does before it renders.
    const StudySetup setup = makeStudySetup(f.scene);
    int width = f.scene.render.width, height = f.scene.render.height;
    if (p.has("--size")) std::tie(width, height) = ArgParser::toSize(p.get("--size"), "--size");
    for (int i = 0; i < frames; ++i)
        drawDatasetFrame(setup, varies, std::uint64_t(seed), i, width, height);
    const int n = std::min(f.tasks, frames);
    std::ostringstream lists;
    for (int t = 0; t < n; ++t) {
        std::string list;
        for (int i = t; i < frames; i += n) list += (list.empty() ? "" : ",") + std::to_string(i);
        lists << " " << list;
    }
    std::ostringstream array;
    array << header("vitreo-dataset", f.dir, f.partition, true) << "LISTS=(" << lists.str()
          << " )\n"
          << shellJoin(dataset) << " --internal-worker-frames "
          << "\"${LISTS[$SLURM_ARRAY_TASK_ID]}\"\n";
    std::ostringstream merge;
    merge << header("vitreo-dataset-merge", f.dir, f.partition, false) << shellJoin(dataset)
          << "\n";
    return {{"dataset", array.str(), n}, {"merge", merge.str(), std::nullopt, "afterany"}};
}

// A sequence: simulate once, render blocks of frames from the cache, check the result.
std::vector<Job> sequenceJobs(const ArgParser& p, const FarmSetup& f) {
    std::vector<Job> jobs;
    int last = f.scene.frames - 1;
    if (p.has("--frames")) last = ArgParser::toRange(p.get("--frames"), "--frames").second;
    if (last >= f.scene.frames)
        throw UsageError("--frames: the f.scene has frames 0:" +
                         std::to_string(f.scene.frames - 1));
    const int frames = last + 1, n = std::min(f.tasks, frames);
    std::ostringstream sim;
    sim << header("vitreo-simulate", f.dir, f.partition, false)
        << shellJoin({f.exe, "simulate", f.scenePath.string(), "--frames",
                      "0:" + std::to_string(last), "-o", (f.dir / "cache").string(), "--quiet"})
        << "\n";
    std::ostringstream render;
    render << header("vitreo-render", f.dir, f.partition, true) << "FRAMES=" << frames
           << "; TASKS=" << n << "; ID=$SLURM_ARRAY_TASK_ID\n"
           << "FIRST=$(( ID * FRAMES / TASKS )); LAST=$(( (ID + 1) * FRAMES / TASKS - 1 ))\n"
           << "mkdir -p " << shellQuote((f.dir / "parts").string()) << "\n"
           << shellJoin({f.exe, "render", "--cache", (f.dir / "cache").string()})
           << " --frames \"$FIRST:$LAST\" " << shellJoin(f.sizeArgs)
           << (f.sizeArgs.empty() ? "" : " ")
           << shellJoin({"-o", (f.dir / "frames").string(), "--quiet", "--summary"}) << " "
           << shellQuote((f.dir / "parts").string()) << "/summary_$(printf %04d $ID).json\n";
    std::ostringstream check;
    check << header("vitreo-check", f.dir, f.partition, false)
          << shellJoin({f.exe, "farm", "--internal-check", f.dir.string()}) << "\n";
    jobs.push_back({"simulate", sim.str(), std::nullopt});
    jobs.push_back({"render", render.str(), n});
    jobs.push_back({"check", check.str(), std::nullopt, "afterany"});
    return jobs;
}

}  // namespace

int runFarm(const Args& args) {
    if (args.size() == 2 && args[0] == "--internal-check") return checkSequence(args[1]);
    ArgParser p("vitreo farm",
                "Run a scene's sequence, or a shadow-study sweep, on a Slurm cluster: simulate "
                "once into DIR/cache,\nrender blocks of frames (or configurations) in a job "
                "array, then a dependent job checks the\nresult is complete and writes "
                "DIR/summary.json. DIR must be on storage every node sees.");
    p.positional("SCENE", "scene file")
        .flag({"--slurm"}, "submit to Slurm with sbatch (the supported scheduler)")
        .option({"--partition"}, "P", "Slurm partition (default: the cluster's default)")
        .option({"--tasks"}, "N", "array tasks (blocks of frames or configurations)", "4")
        .option({"--sweep"}, "NAME=FROM:TO:STEP",
                "run a shadow-study sweep instead of the sequence (as vitreo shadow-study)",
                std::nullopt, true)
        .flag({"--dataset"},
              "render a randomised dataset instead (as vitreo dataset, with --vary, -n, --seed)")
        .option({"--vary"}, "NAME=DIST", "with --dataset: a parameter's distribution", std::nullopt,
                true)
        .option({"-n"}, "N", "with --dataset: the number of frames", "100")
        .option({"--seed"}, "S", "with --dataset: the draws' seed", "1")
        .option({"--size"}, "WxH", "image size (default: the scene's)")
        .option({"--frames"}, "0:B", "frames 0 to B only (default: all)")
        .option({"-o", "--output"}, "DIR", "output folder on shared storage")
        .flag({"--dry-run"}, "print the batch scripts instead of submitting them")
        .epilog(
            "Outputs: DIR/frames/frame_0000.png ..., DIR/summary.json (sequence) or the files "
            "of vitreo shadow-study\n(sweep); batch scripts and logs in DIR/slurm/. Re-running a "
            "failed task (or the whole farm command)\ncompletes the work: finished files are "
            "complete and kept.");
    if (!p.parse(args)) return 0;
    if (!p.has("--slurm"))
        throw UsageError("vitreo farm: --slurm is required (the only scheduler supported)");
    if (!p.has("-o")) throw UsageError("vitreo farm: missing -o DIR");
    FarmSetup f;
    f.tasks = int(p.getInt("--tasks", 1, 10000));
    f.partition = p.has("--partition") ? p.get("--partition") : "";
    f.scenePath = fs::absolute(p.get("SCENE"));
    f.dir = fs::absolute(fs::path(p.get("-o"))).lexically_normal();
    f.scene = loadScene(f.scenePath);
    // The jobs run elsewhere and later: a bad mesh, image or gel is found here, not there.
    checkSceneInputs(f.scene, true);
    f.exe = selfExe().string();
    if (p.has("--size")) {
        ArgParser::toSize(p.get("--size"), "--size");
        f.sizeArgs = {"--size", p.get("--size")};
    }
    const bool dryRun = p.has("--dry-run");

    if (p.has("--dataset") && p.has("--sweep"))
        throw UsageError("vitreo farm: --dataset and --sweep are two different runs; give one");
    for (const char* o : {"--vary", "-n", "--seed"})
        if (!p.has("--dataset") && p.has(o))
            throw UsageError(std::string("vitreo farm: ") + o + " needs --dataset");
    const std::vector<Job> jobs = p.has("--dataset") ? datasetJobs(p, f)
                                  : p.has("--sweep") ? sweepJobs(p, f)
                                                     : sequenceJobs(p, f);

    if (dryRun) {
        for (const Job& j : jobs) {
            std::cout << "# --- " << j.name << ".sbatch";
            if (j.arrayTasks) std::cout << " (sbatch --array=0-" << *j.arrayTasks - 1 << ")";
            if (&j != &jobs.front()) std::cout << " (--dependency=" << j.dependencyType << ")";
            std::cout << "\n" << j.script << "\n";
        }
        return 0;
    }
    prepareOutputFolder(f.dir / "slurm" / "logs");
    std::string dependency;
    for (const Job& j : jobs) {
        const fs::path script = f.dir / "slurm" / (j.name + ".sbatch");
        writeTextAtomically(script, j.script);
        const int id =
            submit(script, f.partition,
                   dependency.empty() ? "" : j.dependencyType + ":" + dependency, j.arrayTasks);
        dependency = std::to_string(id);
        std::cout << j.name << " job " << id;
        if (j.arrayTasks) std::cout << " (array of " << *j.arrayTasks << " tasks)";
        std::cout << "\n";
    }
    return 0;
}

}  // namespace vitreo
