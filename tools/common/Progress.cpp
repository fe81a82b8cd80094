#include "tools/common/Progress.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>

namespace vitreo {

namespace {
std::atomic<bool> gInterrupted{false};
extern "C" void onSignal(int) {
    gInterrupted = true;
}
}  // namespace

void installInterruptHandler() {
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
}

bool interrupted() {
    return gInterrupted;
}

Progress::Progress(std::string what, int total, bool quiet)
    : mWhat(std::move(what)),
      mTotal(total),
      mQuiet(quiet),
      mTerminal(isatty(STDERR_FILENO)),
      mStart(std::chrono::steady_clock::now()) {}

void Progress::step(int done, const std::string& detail) {
    if (mQuiet) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
    const double rate = elapsed > 0 ? done / elapsed : 0;
    const double eta = rate > 0 ? (mTotal - done) / rate : 0;
    if (mTerminal) {
        const int width = 30, filled = mTotal > 0 ? width * done / mTotal : width;
        std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d %.2f frames/s ETA %.0fs %s\033[K", mWhat.c_str(),
                     filled, "##############################", width - filled, "", done, mTotal,
                     rate, eta, detail.c_str());
    } else {
        std::fprintf(stderr, "%s: frame %d/%d (%.2f frames/s, ETA %.0f s) %s\n", mWhat.c_str(),
                     done, mTotal, rate, eta, detail.c_str());
    }
    std::fflush(stderr);
}

void Progress::finish() {
    if (!mQuiet && mTerminal) std::fprintf(stderr, "\n");
}

}  // namespace vitreo
