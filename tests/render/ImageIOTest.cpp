// Image files: 8- and 16-bit PNG and EXR, written atomically (no temporary left behind).
#include <filesystem>

#include "render/Error.h"
#include "render/ImageIO.h"
#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

TEST(ImageIO, WritesPng8And16AndExrAtomically) {
    cv::Mat linear(8, 12, CV_32FC4, cv::Scalar(0.5f, 0.25f, 0.0f, 1.0f));
    const std::string png = test::outputPath("io8.png"), png16 = test::outputPath("io16.png"),
                      exr = test::outputPath("io.exr");
    writeImage(png, linearToSrgb8(linear));
    writeImage(png16, linear, true);
    writeImage(exr, linear);
    const cv::Mat a = readImageRgba(png);
    EXPECT_EQ(a.type(), CV_8UC4);
    EXPECT_EQ(a.at<cv::Vec4b>(0, 0), cv::Vec4b(188, 137, 0, 255));  // sRGB of 0.5, 0.25
    EXPECT_EQ(readImageRgba(png16).type(), CV_16UC4);
    EXPECT_TRUE(std::filesystem::exists(exr));
    for (const auto& e : std::filesystem::directory_iterator(test::outputPath("")))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_THROW(writeImage(test::outputPath("no-such-folder/x.png"), a), RenderError);
    EXPECT_THROW(writeImage(test::outputPath("x.bmp"), a), RenderError);
}

}  // namespace
}  // namespace vitreo::render
