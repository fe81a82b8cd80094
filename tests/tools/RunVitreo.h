// The one way the tools' tests run the `vitreo` program: as a user would, through a shell,
// with stdout and stderr captured apart and stdin closed.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/common/ReadFile.h"
#include "tools/common/ShellQuote.h"

namespace vitreo::test {

struct RunResult {
    /// The exit code, or 128 + the signal's number when the process was killed (as shells
    /// report it), so that a crash never reads as an ordinary error code.
    int exitCode = -1;
    std::string out, err;
    std::string all() const { return out + err; }
};

/// A folder under the build tree for a test's outputs, removed first (created by the caller
/// or the program under test).
inline std::filesystem::path testOutputDir(const std::string& name) {
    const std::filesystem::path dir =
        std::filesystem::path(VITREO_BINARY_DIR) / "test-output" / name;
    std::filesystem::remove_all(dir);
    return dir;
}

/// Runs a shell command line, capturing stdout and stderr.
inline RunResult runShell(const std::string& commandLine) {
    static int counter = 0;
    const std::filesystem::path dir =
        std::filesystem::path(VITREO_BINARY_DIR) / "test-output" / ".run";
    std::filesystem::create_directories(dir);
    const std::string tag = std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const std::filesystem::path out = dir / ("out-" + tag), err = dir / ("err-" + tag);
    const int status = std::system(("( " + commandLine + " ) >" + shellQuote(out.string()) + " 2>" +
                                    shellQuote(err.string()) + " </dev/null")
                                       .c_str());
    RunResult r;
    if (WIFEXITED(status)) r.exitCode = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.exitCode = 128 + WTERMSIG(status);
    r.out = readFileText(out);
    r.err = readFileText(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

/// Runs `vitreo ARGS...`, each argument one word; `env` is prefixed as shell assignments
/// (e.g. "VITREO_THREADS=1").
inline RunResult runVitreo(const std::vector<std::string>& args, const std::string& env = "") {
    std::vector<std::string> words{VITREO_EXE};
    words.insert(words.end(), args.begin(), args.end());
    return runShell((env.empty() ? "" : env + " ") + shellJoin(words));
}

/// Runs `vitreo` with an argument string that the shell splits (for tests written as command
/// lines a user would type).
inline RunResult runVitreoLine(const std::string& args, const std::string& env = "") {
    return runShell((env.empty() ? "" : env + " ") + shellQuote(VITREO_EXE) + " " + args);
}

/// Whether `name` is on PATH (the peers some tests compare against).
inline bool haveProgram(const std::string& name) {
    return std::system(("command -v " + shellQuote(name) + " >/dev/null 2>&1").c_str()) == 0;
}

inline int lineCount(const std::string& s) {
    return int(std::count(s.begin(), s.end(), '\n'));
}

}  // namespace vitreo::test
