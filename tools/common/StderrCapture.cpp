#include "tools/common/StderrCapture.h"

#include <sys/mman.h>
#include <unistd.h>

#include <fcntl.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <mutex>

namespace vitreo {

namespace {

// File descriptor 2 is the process's: one capture at a time holds it. A capture that starts
// while another holds it (images decoded on several threads) captures nothing; the other's
// restores the descriptor, so stderr is never lost.
std::mutex gCaptureMutex;

}  // namespace

StderrCapture::StderrCapture() {
    if (!gCaptureMutex.try_lock()) return;
    std::cerr.flush();
    std::fflush(stderr);
    mSaved = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 0);
    mFile = ::memfd_create("vitreo-stderr", MFD_CLOEXEC);
    if (mSaved < 0 || mFile < 0 || ::dup2(mFile, STDERR_FILENO) < 0) {
        // Not capturing is better than failing: the library's lines then show as before.
        if (mSaved >= 0) ::close(mSaved);
        if (mFile >= 0) ::close(mFile);
        mSaved = mFile = -1;
        gCaptureMutex.unlock();
    }
}

StderrCapture::~StderrCapture() {
    try {
        finish();
    } catch (...) {
        // finish() restored the descriptor before anything that can throw.
    }
}

std::string StderrCapture::finish() {
    if (mSaved < 0) return {};
    std::cerr.flush();
    std::fflush(stderr);
    ::dup2(mSaved, STDERR_FILENO);
    ::close(mSaved);
    mSaved = -1;
    gCaptureMutex.unlock();
    // The tail is enough: the last line is what the library said last.
    const off_t size = ::lseek(mFile, 0, SEEK_END);
    std::string text;
    if (size > 0) {
        const off_t from = std::max<off_t>(0, size - 4096);
        text.assign(std::size_t(size - from), '\0');
        const ssize_t got = ::pread(mFile, text.data(), text.size(), from);
        text.resize(got > 0 ? std::size_t(got) : 0);
    }
    ::close(mFile);
    mFile = -1;
    while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' '))
        text.pop_back();
    std::string line = text.substr(text.find_last_of('\n') + 1);
    if (line.size() > 200) line = line.substr(0, 197) + "...";
    // Only printable ASCII reaches the one line vitreo prints.
    std::replace_if(
        line.begin(), line.end(), [](char c) { return c < ' ' || c > '~'; }, '?');
    return line;
}

void rethrowWithDetail(std::exception_ptr error, const std::string& detail) {
    try {
        std::rethrow_exception(error);
    } catch (const UsageError& e) {
        throw UsageError(e.what() + detail);
    } catch (const InputError& e) {
        throw InputError(e.what() + detail);
    } catch (const IoError& e) {
        throw IoError(e.what() + detail);
    } catch (const ValueError& e) {
        throw ValueError(e.what() + detail);
    } catch (const Error& e) {
        // A type of a higher layer (render's GlError) becomes the family's base: main() maps
        // it to the same exit code.
        throw Error(e.what() + detail);
    }
}

}  // namespace vitreo
