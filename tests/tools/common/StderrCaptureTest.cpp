// What a library prints on stderr while captured reaches neither the terminal nor the user as
// a second line: it becomes part of the one error message, or is dropped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/Error.h"
#include "tools/common/StderrCapture.h"

namespace vitreo {
namespace {

// Points file descriptor 2 at a file for the test's life, to see what escapes a capture.
class StderrToFile {
public:
    explicit StderrToFile(const std::string& path) : mPath(path) {
        std::fflush(stderr);
        mSaved = dup(2);
        FILE* f = std::fopen(path.c_str(), "w");
        dup2(fileno(f), 2);
        std::fclose(f);
    }
    ~StderrToFile() { restore(); }
    std::string restore() {
        if (mSaved >= 0) {
            std::fflush(stderr);
            dup2(mSaved, 2);
            close(mSaved);
            mSaved = -1;
        }
        std::stringstream s;
        s << std::ifstream(mPath).rdbuf();
        return s.str();
    }

private:
    std::string mPath;
    int mSaved = -1;
};

TEST(StderrCapture, ReturnsTheLastLineAndLetsNothingThrough) {
    StderrToFile outer(std::string(VITREO_BINARY_DIR) + "/stderr-capture-test.txt");
    {
        StderrCapture capture;
        std::fprintf(stderr, "libpng warning: iCCP: known incorrect sRGB profile\n");
        std::fprintf(stderr, "libpng error: IDAT: incorrect header check\n\n");
        EXPECT_EQ(capture.finish(), "libpng error: IDAT: incorrect header check");
        EXPECT_EQ(capture.finish(), "");
    }
    std::fprintf(stderr, "after\n");
    EXPECT_EQ(outer.restore(), "after\n");
}

TEST(StderrCapture, AnErrorCarriesWhatTheLibrarySaidAndKeepsItsType) {
    StderrToFile outer(std::string(VITREO_BINARY_DIR) + "/stderr-capture-test-2.txt");
    try {
        withStderrCaptured(
            [] {
                std::fprintf(stderr, "Map  is not registered\n");
                throw InputError("f.vdb: truncated");
            },
            "OpenVDB");
        ADD_FAILURE() << "no error";
    } catch (const InputError& e) {
        EXPECT_STREQ(e.what(), "f.vdb: truncated; OpenVDB said: Map  is not registered");
    }
    EXPECT_EQ(withStderrCaptured([] {
                  std::fprintf(stderr, "chatter\n");
                  return 7;
              }),
              7);
    EXPECT_EQ(outer.restore(), "");
}

}  // namespace
}  // namespace vitreo
