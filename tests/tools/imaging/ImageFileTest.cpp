// Image files (tools/imaging/ImageFile.h): 8- and 16-bit PNG and EXR written atomically (no
// temporary left behind), read back as RGBA, and every failure one of the family's errors
// naming the file. The sRGB curve (tools/imaging/Srgb.h) is checked against its definition.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <opencv2/core.hpp>
#include <string>

#include "core/Error.h"
#include "tests/tools/RunVitreo.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/Srgb.h"

namespace fs = std::filesystem;

namespace vitreo {
namespace {

fs::path scratch(const std::string& test) {
    const fs::path dir = test::testOutputDir("image-file/" + test);
    fs::create_directories(dir);
    return dir;
}

// The message of the error `f` throws (empty when it throws none).
template <typename F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(ImageFile, WritesPng8And16AndExrAtomically) {
    const fs::path dir = scratch("formats");
    cv::Mat linear(8, 12, CV_32FC4, cv::Scalar(0.5f, 0.25f, 0.0f, 1.0f));
    const fs::path png = dir / "io8.png", png16 = dir / "io16.png", exr = dir / "io.exr";
    writeImage(png, linearToSrgb8(linear));
    writeImage(png16, linear, true);
    writeImage(exr, linear);
    const cv::Mat a = readImageRgba(png);
    EXPECT_EQ(a.type(), CV_8UC4);
    EXPECT_EQ(a.at<cv::Vec4b>(0, 0), cv::Vec4b(188, 137, 0, 255));  // sRGB of 0.5, 0.25
    EXPECT_EQ(readImageRgba(png16).type(), CV_16UC4);
    EXPECT_TRUE(fs::exists(exr));
    for (const auto& e : fs::directory_iterator(dir))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_THROW(writeImage(dir / "no-such-folder/x.png", a), IoError);
    EXPECT_THROW(writeImage(dir / "x.bmp", a), ValueError);
}

TEST(ImageFile, ReadsBackWhatItWrote) {
    const fs::path dir = scratch("round-trip");
    cv::Mat rgba(5, 7, CV_8UC4);
    for (int y = 0; y < rgba.rows; ++y)
        for (int x = 0; x < rgba.cols; ++x)
            rgba.at<cv::Vec4b>(y, x) = cv::Vec4b(x * 30, y * 50, 7, 100 + x);
    writeImage(dir / "a.png", rgba);
    const cv::Mat back = readImageRgba(dir / "a.png");
    ASSERT_EQ(back.type(), CV_8UC4);
    EXPECT_EQ(cv::norm(back, rgba, cv::NORM_INF), 0);  // R, G, B, A order both ways
    // An 8-bit image widened to 16 bits: v * 257, so that 255 stays full scale.
    writeImage(dir / "a16.png", rgba, true);
    const cv::Mat wide = readImageRgba(dir / "a16.png");
    ASSERT_EQ(wide.type(), CV_16UC4);
    EXPECT_EQ(wide.at<cv::Vec4w>(2, 3), cv::Vec4w(90 * 257, 100 * 257, 7 * 257, 103 * 257));
    // A linear float image in EXR comes back as it was.
    cv::Mat linear(3, 4, CV_32FC4, cv::Scalar(0.125f, 2.5f, 0.0f, 0.75f));
    writeImage(dir / "l.exr", linear);
    const cv::Mat exr = readImageRgba(dir / "l.exr");
    ASSERT_EQ(exr.type(), CV_32FC4);
    EXPECT_EQ(exr.at<cv::Vec4f>(1, 1), cv::Vec4f(0.125f, 2.5f, 0.0f, 0.75f));
}

TEST(ImageFile, GrayAndRgbFilesGainAnOpaqueAlpha) {
    const fs::path dir = scratch("channels");
    const cv::Mat gray(2, 3, CV_8UC1, cv::Scalar(40));
    const std::vector<unsigned char> png = encodePngBytes(gray);
    std::ofstream(dir / "gray.png", std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    const cv::Mat rgba = readImageRgba(dir / "gray.png");
    ASSERT_EQ(rgba.type(), CV_8UC4);
    EXPECT_EQ(rgba.at<cv::Vec4b>(1, 2), cv::Vec4b(40, 40, 40, 255));
    const cv::Mat rgb(1, 1, CV_8UC3, cv::Scalar(10, 20, 30));
    const cv::Mat decoded = decodeImageBytes(encodePngBytes(rgb), "rgb");
    ASSERT_EQ(decoded.type(), CV_8UC3);
    EXPECT_EQ(decoded.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 30));
}

TEST(ImageFile, ErrorsAreOfTheFamilyAndNameTheFile) {
    const fs::path dir = scratch("errors");
    const cv::Mat rgba(4, 4, CV_8UC4, cv::Scalar(1, 2, 3, 4));
    const cv::Mat linear(4, 4, CV_32FC4, cv::Scalar(0.5f, 0.5f, 0.5f, 1.0f));
    EXPECT_THROW(writeImage(dir / "x.png", cv::Mat()), ValueError);
    EXPECT_THROW(writeImage(dir / "x.png", cv::Mat(4, 4, CV_8UC3)), ValueError);
    EXPECT_THROW(writeImage(dir / "x.png", cv::Mat(4, 4, CV_64FC4)), ValueError);
    EXPECT_THROW(writeImage(dir / "x.exr", rgba), ValueError);  // EXR wants linear float
    EXPECT_THROW(linearToSrgb8(rgba), ValueError);              // not cv::Exception
    for (const fs::path& bad : {dir / "x.bmp", dir / "none/x.png"}) {
        const std::string msg = errorOf([&] { writeImage(bad, linear); });
        EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
    }
    EXPECT_FALSE(fs::exists(dir / "x.png"));

    std::ofstream(dir / "junk.png") << "not a PNG";
    std::ofstream(dir / "empty.png");
    for (const fs::path& bad : {dir / "absent.png", dir / "junk.png", dir / "empty.png", dir}) {
        EXPECT_THROW(readImageRgba(bad), IoError) << bad;
        const std::string msg = errorOf([&] { readImageRgba(bad); });
        EXPECT_NE(msg.find(bad.string()), std::string::npos) << msg;
    }
    const unsigned char junk[] = {1, 2, 3};
    EXPECT_THROW(decodeImageBytes(junk, "junk"), IoError);
    EXPECT_THROW(encodePngBytes(cv::Mat(2, 2, CV_32FC3)), ValueError);
    EXPECT_THROW(encodePngBytes(cv::Mat(2, 2, CV_8UC2)), ValueError);
}

TEST(Srgb, CurveAndTableFollowTheDefinition) {
    // IEC 61966-2-1: linear below 0.04045 (encoded) / 0.0031308 (linear), a 2.4 power above.
    EXPECT_DOUBLE_EQ(srgbToLinear(0.04), 0.04 / 12.92);
    EXPECT_DOUBLE_EQ(srgbToLinear(0.5), std::pow((0.5 + 0.055) / 1.055, 2.4));
    EXPECT_EQ(srgbToLinear(0.0), 0.0);
    EXPECT_DOUBLE_EQ(srgbToLinear(1.0), 1.0);
    EXPECT_FLOAT_EQ(linearToSrgb(0.002f), 12.92f * 0.002f);
    EXPECT_EQ(linearToSrgb(-1.0f), 0.0f);  // clamped
    EXPECT_FLOAT_EQ(linearToSrgb(2.0f), 1.0f);
    for (int v = 0; v < 256; ++v) {
        // The 8-bit lookup is the 16-bit table at 257 v, and exactly the curve at v / 255.
        EXPECT_EQ(srgb8ToLinear(static_cast<std::uint8_t>(v)),
                  static_cast<float>(srgbToLinear(v / 255.0)))
            << v;
        EXPECT_NEAR(linearToSrgb(static_cast<float>(srgbToLinear(v / 255.0))) * 255.0f, v, 1e-3)
            << v;
    }
    EXPECT_EQ(srgbToLinearTable()[32768], static_cast<float>(srgbToLinear(32768 / 65535.0)));
}

}  // namespace
}  // namespace vitreo
