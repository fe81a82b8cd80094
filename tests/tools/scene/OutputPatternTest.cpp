// Output patterns: the frame number is substituted as text (never through printf), and every
// malformed pattern is refused with what was expected.
#include <gtest/gtest.h>

#include "core/Error.h"
#include "tools/scene/OutputPattern.h"

using vitreo::OutputPattern;
using vitreo::ValueError;

TEST(OutputPattern, SubstitutesTheFrameNumberAsPrintfWould) {
    EXPECT_EQ(OutputPattern().fileName(7), "frame_0007.png");
    EXPECT_EQ(OutputPattern("f_%04d.png").fileName(12345), "f_12345.png");
    EXPECT_EQ(OutputPattern("%d.exr").fileName(3), "3.exr");
    EXPECT_EQ(OutputPattern("x%5d.png").fileName(42), "x   42.png");
    EXPECT_EQ(OutputPattern("100%%_%03d.PNG").fileName(9), "100%_009.PNG");
    EXPECT_FALSE(OutputPattern("a_%04d.png").linear());
    EXPECT_TRUE(OutputPattern("a_%04d.exr").linear());
}

TEST(OutputPattern, RefusesWhatPrintfWouldMisread) {
    for (const char* bad : {"%n%04d.png", "%s_%04d.png", "frame_%04d_%04d.png", "frame.png",
                            "frame_%04x.png", "frame_%04d.bmp", "frame_%04d", "sub/frame_%04d.png",
                            "frame_%-4d.png", "frame_%123d.png", "frame_%", "%.png"}) {
        SCOPED_TRACE(bad);
        EXPECT_THROW(OutputPattern{bad}, ValueError);
    }
    try {
        OutputPattern("%n%04d.png");
        FAIL() << "no error";
    } catch (const ValueError& e) {
        EXPECT_NE(std::string(e.what()).find("%04d"), std::string::npos) << e.what();
    }
}
