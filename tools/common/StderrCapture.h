// Third-party libraries print their own warnings and errors on stderr (FFmpeg through
// OpenCV, assimp, OpenVDB); vitreo's contract is one line per error. While a
// StderrCapture lives, file descriptor 2 writes to an anonymous in-memory file, so that what a
// library says can become part of vitreo's message instead of lines beside it. One capture
// holds the descriptor at a time; one started meanwhile (on another thread) captures nothing.
#pragma once

#include <exception>
#include <string>
#include <utility>

#include "core/Error.h"

namespace vitreo {

class StderrCapture {
public:
    StderrCapture();
    ~StderrCapture();
    StderrCapture(const StderrCapture&) = delete;
    StderrCapture& operator=(const StderrCapture&) = delete;

    /// Restores stderr and returns the last non-empty line written meanwhile (at most 200
    /// characters; empty when nothing was). Later calls return "".
    std::string finish();

private:
    int mSaved = -1, mFile = -1;
};

/// Throws the vitreo::Error held by `error` again, with `detail` appended to its message: as a
/// UsageError, InputError, IoError or ValueError when it is one, as an Error otherwise; any
/// other exception is rethrown unchanged.
[[noreturn]] void rethrowWithDetail(std::exception_ptr error, const std::string& detail);

/// Runs `fn()` with stderr captured. When it throws one of the error family, the message gets
/// what the library printed ("...; the decoder said: libpng error: ..."); whatever was printed
/// otherwise is dropped.
template <class F>
decltype(auto) withStderrCaptured(F&& fn, const char* speaker = "the library") {
    StderrCapture capture;
    try {
        return std::forward<F>(fn)();
    } catch (const Error&) {
        const std::string said = capture.finish();
        rethrowWithDetail(
            std::current_exception(),
            said.empty() ? std::string() : "; " + std::string(speaker) + " said: " + said);
    }
}

}  // namespace vitreo
