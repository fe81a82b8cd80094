// `vitreo farm SCENE --slurm -o DIR`: runs a sequence (or a shadow-study sweep) on a Slurm
// cluster instead of a scheduler of our own. Three jobs:
//   1. simulate once into DIR/cache (shared storage),
//   2. a job array whose tasks each render a block of frames from the cache
//      (for a sweep: a block of configurations),
//   3. a job depending on the array that checks the sequence is complete and writes
//      DIR/summary.json (for a sweep: merges the rows into study.csv and the plots).
// Every task writes only complete files (temporary name, then rename), so a failed or
// preempted task can simply run again; the frames are byte-identical to a one-machine run.
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tools/AtomicFile.h"
#include "tools/Cli.h"
#include "tools/Commands.h"
#include "tools/Error.h"
#include "tools/FrameCache.h"
#include "tools/SceneJson.h"
#include "tools/ShadowStudy.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

// Quotes a word for bash (single quotes, embedded quotes escaped).
std::string shellQuote(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

std::string joinQuoted(const std::vector<std::string>& words) {
    std::string out;
    for (const std::string& w : words) out += (out.empty() ? "" : " ") + shellQuote(w);
    return out;
}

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
    for (int f = 0; f < info.frames; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", f);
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
    const int tasks = int(p.getInt("--tasks", 1, 10000));
    const std::string partition = p.has("--partition") ? p.get("--partition") : "";
    const fs::path scenePath = fs::absolute(p.get("SCENE"));
    const fs::path dir = fs::absolute(fs::path(p.get("-o"))).lexically_normal();
    const Scene scene = loadScene(scenePath);
    const bool dryRun = p.has("--dry-run");
    const std::string exe = selfExe().string();
    std::vector<std::string> sizeArgs;
    if (p.has("--size")) {
        ArgParser::toSize(p.get("--size"), "--size");
        sizeArgs = {"--size", p.get("--size")};
    }

    std::vector<Job> jobs;
    if (p.has("--sweep")) {
        // A sweep: one array task per block of configurations; the final job merges the rows
        // (and renders any that a failed task left, so it also completes the study).
        std::vector<std::string> study{exe, "shadow-study", scenePath.string()};
        for (const std::string& s : p.getAll("--sweep")) study.insert(study.end(), {"--sweep", s});
        study.insert(study.end(), sizeArgs.begin(), sizeArgs.end());
        study.insert(study.end(), {"-o", dir.string(), "--quiet"});
        const StudySetup setup = makeStudySetup(scene);
        std::vector<Sweep> sweeps;
        for (const std::string& s : p.getAll("--sweep")) sweeps.push_back(parseSweep(s));
        const std::vector<StudyConfig> configs = expandSweeps(setup, sweeps);
        int width = scene.render.width, height = scene.render.height;
        if (p.has("--size")) std::tie(width, height) = ArgParser::toSize(p.get("--size"), "--size");
        for (const StudyConfig& c : configs) validateConfig(setup, c, width, height);
        const int n = std::min<int>(tasks, int(configs.size()));
        std::ostringstream lists;
        for (int t = 0; t < n; ++t) {
            std::string list;
            for (std::size_t c = std::size_t(t); c < configs.size(); c += std::size_t(n))
                list += (list.empty() ? "" : ",") + std::to_string(c);
            lists << " " << list;
        }
        std::ostringstream array;
        array << header("vitreo-study", dir, partition, true) << "LISTS=(" << lists.str() << " )\n"
              << "mkdir -p " << shellQuote((dir / "rows").string()) << " "
              << shellQuote((dir / "renders").string()) << "\n"
              << joinQuoted(study) << " --internal-worker-configs "
              << "\"${LISTS[$SLURM_ARRAY_TASK_ID]}\"\n";
        std::ostringstream merge;
        merge << header("vitreo-study-merge", dir, partition, false) << joinQuoted(study) << "\n";
        jobs.push_back({"study", array.str(), n});
        jobs.push_back({"merge", merge.str(), std::nullopt, "afterany"});
    } else {
        int last = scene.frames - 1;
        if (p.has("--frames")) last = ArgParser::toRange(p.get("--frames"), "--frames").second;
        if (last >= scene.frames)
            throw UsageError("--frames: the scene has frames 0:" +
                             std::to_string(scene.frames - 1));
        const int frames = last + 1, n = std::min(tasks, frames);
        std::ostringstream sim;
        sim << header("vitreo-simulate", dir, partition, false)
            << joinQuoted({exe, "simulate", scenePath.string(), "--frames",
                           "0:" + std::to_string(last), "-o", (dir / "cache").string(), "--quiet"})
            << "\n";
        std::ostringstream render;
        render << header("vitreo-render", dir, partition, true) << "FRAMES=" << frames
               << "; TASKS=" << n << "; ID=$SLURM_ARRAY_TASK_ID\n"
               << "FIRST=$(( ID * FRAMES / TASKS )); LAST=$(( (ID + 1) * FRAMES / TASKS - 1 ))\n"
               << "mkdir -p " << shellQuote((dir / "parts").string()) << "\n"
               << joinQuoted({exe, "render", "--cache", (dir / "cache").string()})
               << " --frames \"$FIRST:$LAST\" " << joinQuoted(sizeArgs)
               << (sizeArgs.empty() ? "" : " ")
               << joinQuoted({"-o", (dir / "frames").string(), "--quiet", "--summary"}) << " "
               << shellQuote((dir / "parts").string()) << "/summary_$(printf %04d $ID).json\n";
        std::ostringstream check;
        check << header("vitreo-check", dir, partition, false)
              << joinQuoted({exe, "farm", "--internal-check", dir.string()}) << "\n";
        jobs.push_back({"simulate", sim.str(), std::nullopt});
        jobs.push_back({"render", render.str(), n});
        jobs.push_back({"check", check.str(), std::nullopt, "afterany"});
    }

    if (dryRun) {
        for (const Job& j : jobs) {
            std::cout << "# --- " << j.name << ".sbatch";
            if (j.arrayTasks) std::cout << " (sbatch --array=0-" << *j.arrayTasks - 1 << ")";
            if (&j != &jobs.front()) std::cout << " (--dependency=" << j.dependencyType << ")";
            std::cout << "\n" << j.script << "\n";
        }
        return 0;
    }
    prepareOutputFolder(dir / "slurm" / "logs");
    std::string dependency;
    for (const Job& j : jobs) {
        const fs::path script = dir / "slurm" / (j.name + ".sbatch");
        writeTextAtomically(script, j.script);
        const int id =
            submit(script, partition, dependency.empty() ? "" : j.dependencyType + ":" + dependency,
                   j.arrayTasks);
        dependency = std::to_string(id);
        std::cout << j.name << " job " << id;
        if (j.arrayTasks) std::cout << " (array of " << *j.arrayTasks << " tasks)";
        std::cout << "\n";
    }
    return 0;
}

}  // namespace vitreo
