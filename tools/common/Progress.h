// Progress of a frame loop: a bar with rate and ETA on a terminal, plain lines otherwise,
// nothing with --quiet. Also the Ctrl-C / kill hook: the loop stops after the current frame,
// so only complete files are left.
#pragma once

#include <chrono>
#include <string>

namespace vitreo {

class Progress {
public:
    Progress(std::string what, int total, bool quiet);
    void step(int done, const std::string& detail = "");
    void finish();

private:
    std::string mWhat;
    int mTotal;
    bool mQuiet, mTerminal;
    std::chrono::steady_clock::time_point mStart;
};

/// Installs SIGINT/SIGTERM handlers that set a flag (once per process).
void installInterruptHandler();
/// True once the user asked to stop; loops check it between frames.
bool interrupted();

}  // namespace vitreo
