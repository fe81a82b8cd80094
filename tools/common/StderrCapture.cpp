#include "tools/common/StderrCapture.h"

#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>

namespace vitreo {

StderrCapture::StderrCapture() {
    std::cerr.flush();
    std::fflush(stderr);
    mSaved = ::dup(STDERR_FILENO);
    mFile = ::memfd_create("vitreo-stderr", MFD_CLOEXEC);
    if (mSaved < 0 || mFile < 0 || ::dup2(mFile, STDERR_FILENO) < 0) {
        // Not capturing is better than failing: the library's lines then show as before.
        if (mSaved >= 0) ::close(mSaved);
        if (mFile >= 0) ::close(mFile);
        mSaved = mFile = -1;
    }
}

StderrCapture::~StderrCapture() {
    finish();
}

std::string StderrCapture::finish() {
    if (mSaved < 0) return {};
    std::cerr.flush();
    std::fflush(stderr);
    ::dup2(mSaved, STDERR_FILENO);
    ::close(mSaved);
    mSaved = -1;
    // The tail is enough: the last line is what the library said last.
    const off_t size = ::lseek(mFile, 0, SEEK_END);
    const off_t from = std::max<off_t>(0, size - 4096);
    std::string text(std::size_t(size - from), '\0');
    const ssize_t got = size > 0 ? ::pread(mFile, text.data(), text.size(), from) : 0;
    text.resize(got > 0 ? std::size_t(got) : 0);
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
        throw Error(e.what() + detail);
    }
}

}  // namespace vitreo
