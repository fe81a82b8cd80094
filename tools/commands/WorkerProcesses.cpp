// Starting, watching and stopping the worker processes.
#include "tools/commands/WorkerProcesses.h"

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <sstream>
#include <thread>

#include "core/Error.h"
#include "tools/common/Cli.h"
#include "tools/common/Progress.h"

extern char** environ;

namespace vitreo {

namespace {

std::vector<pid_t> startWorkers(const std::string& command, const Args& args, const char* option,
                                const std::vector<int>& items, int count) {
    std::vector<pid_t> pids;
    for (int w = 0; w < count; ++w) {
        std::string list;
        for (std::size_t i = std::size_t(w); i < items.size(); i += std::size_t(count))
            list += (list.empty() ? "" : ",") + std::to_string(items[i]);
        std::vector<std::string> argv{"vitreo", command};
        argv.insert(argv.end(), args.begin(), args.end());
        argv.push_back(option);
        argv.push_back(list);
        std::vector<char*> cargv;
        for (std::string& a : argv) cargv.push_back(a.data());
        cargv.push_back(nullptr);
        pid_t pid = 0;
        const int rc = posix_spawn(&pid, "/proc/self/exe", nullptr, nullptr, cargv.data(), environ);
        if (rc != 0) {
            for (pid_t p : pids) kill(p, SIGTERM);
            throw IoError(command + ": cannot start a worker process: " + std::strerror(rc));
        }
        pids.push_back(pid);
    }
    return pids;
}

// Collects the workers that have exited into `status` (exit code, 128 + signal); returns how
// many still run.
std::size_t reapWorkers(const std::vector<pid_t>& pids, std::vector<int>& status) {
    std::size_t running = 0;
    for (std::size_t i = 0; i < pids.size(); ++i) {
        if (status[i] != -1) continue;
        int st = 0;
        if (waitpid(pids[i], &st, WNOHANG) == pids[i])
            status[i] = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
        else
            ++running;
    }
    return running;
}

}  // namespace

std::optional<std::string> takeWorkerOption(const Args& allArgs, const char* option, Args& args) {
    std::optional<std::string> list;
    for (std::size_t i = 0; i < allArgs.size(); ++i) {
        if (allArgs[i] == option && i + 1 < allArgs.size()) {
            list = allArgs[++i];
        } else {
            args.push_back(allArgs[i]);
        }
    }
    return list;
}

std::vector<int> parseWorkerList(const std::string& list, const char* option, int count) {
    std::vector<int> items;
    std::stringstream in(list);
    for (std::string item; std::getline(in, item, ',');)
        items.push_back(int(ArgParser::toInt(item, option, 0, long(count) - 1)));
    return items;
}

void runWorkers(const std::string& command, const Args& args, const char* option,
                const std::vector<int>& items, int count, const std::function<int()>& done,
                bool quiet) {
    const std::vector<pid_t> pids = startWorkers(command, args, option, items, count);
    Progress progress(command, int(items.size()), quiet);
    std::vector<int> status(pids.size(), -1);
    std::size_t running = pids.size();
    int lastDone = -1;
    while (running > 0) {
        running = reapWorkers(pids, status);
        if (interrupted()) {
            for (std::size_t i = 0; i < pids.size(); ++i)
                if (status[i] == -1) kill(pids[i], SIGTERM);
        }
        const int now = done();
        if (now != lastDone) progress.step(now), lastDone = now;
        if (running > 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    progress.finish();
    if (interrupted()) return;
    for (std::size_t i = 0; i < pids.size(); ++i)
        if (status[i] != 0)
            throw IoError(command + ": worker " + std::to_string(i) + " failed (exit status " +
                          std::to_string(status[i]) + "); rerun to finish the missing items");
}

}  // namespace vitreo
