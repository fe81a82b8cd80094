// The program's codecs (tools/imaging/codecs/) against OpenCV's, an independent encoder and
// decoder of the same formats: what one writes the other reads to the same samples.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/Error.h"
#include "tools/imaging/codecs/ExrCodec.h"
#include "tools/imaging/codecs/JpegCodec.h"
#include "tools/imaging/codecs/PngCodec.h"

namespace vitreo::codecs {
namespace {

cv::Mat noise(int rows, int cols, int type, unsigned seed) {
    cv::Mat m(rows, cols, type);
    cv::theRNG().state = seed;
    if (CV_MAT_DEPTH(type) == CV_32F)
        cv::randu(m, -2.0, 40.0);
    else
        cv::randu(m, 0, CV_MAT_DEPTH(type) == CV_8U ? 256 : 65536);
    return m;
}

// OpenCV stores colour as B, G, R(, A).
cv::Mat swapRedBlue(const cv::Mat& m) {
    cv::Mat out = m.clone();
    if (m.channels() >= 3) {
        std::vector<cv::Mat> planes;
        cv::split(m, planes);
        std::swap(planes[0], planes[2]);
        cv::merge(planes, out);
    }
    return out;
}

double maxDifference(const cv::Mat& a, const cv::Mat& b) {
    EXPECT_EQ(a.size(), b.size());
    EXPECT_EQ(a.type(), b.type());
    if (a.size() != b.size() || a.type() != b.type()) return 1e30;
    return cv::norm(a, b, cv::NORM_INF);
}

TEST(Codecs, PngRoundTripsThroughOpenCvBothWays) {
    for (int depth : {CV_8U, CV_16U})
        for (int channels : {1, 2, 3, 4}) {
            SCOPED_TRACE(std::to_string(channels) + " channels, depth " + std::to_string(depth));
            const cv::Mat ours =
                noise(37, 53, CV_MAKETYPE(depth, channels), 7u + unsigned(channels));
            const std::vector<unsigned char> png = encodePng(ours);
            const cv::Mat theirs = cv::imdecode(png, cv::IMREAD_UNCHANGED);
            cv::Mat expected = swapRedBlue(ours);
            if (channels == 2) {  // OpenCV reads gray + alpha as B = G = R, A
                const int pairs[] = {0, 0, 0, 1, 0, 2, 1, 3};
                expected.create(ours.size(), CV_MAKETYPE(depth, 4));
                cv::mixChannels(&ours, 1, &expected, 1, pairs, 4);
            }
            EXPECT_EQ(maxDifference(expected, theirs), 0.0);
            EXPECT_EQ(maxDifference(decodePng(png, "ours.png"), ours), 0.0);
            if (channels == 2) continue;  // OpenCV writes no gray + alpha
            std::vector<unsigned char> written;
            ASSERT_TRUE(cv::imencode(".png", swapRedBlue(ours), written));
            EXPECT_EQ(maxDifference(decodePng(written, "theirs.png"), ours), 0.0);
        }
}

TEST(Codecs, JpegDecodesAsOpenCvDoes) {
    // A smooth image, as photographs are; libjpeg's IDCT may round a sample differently.
    cv::Mat rgb(64, 96, CV_8UC3);
    for (int y = 0; y < rgb.rows; ++y)
        for (int x = 0; x < rgb.cols; ++x)
            rgb.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(2 * x), uchar(3 * y), uchar(x + y));
    for (bool gray : {false, true}) {
        cv::Mat image = rgb;
        if (gray) cv::cvtColor(rgb, image, cv::COLOR_RGB2GRAY);
        std::vector<unsigned char> jpeg;
        ASSERT_TRUE(cv::imencode(".jpg", swapRedBlue(image), jpeg, {cv::IMWRITE_JPEG_QUALITY, 92}));
        const cv::Mat theirs = cv::imdecode(jpeg, cv::IMREAD_UNCHANGED);
        EXPECT_LE(maxDifference(decodeJpeg(jpeg, "a.jpg"), swapRedBlue(theirs)), 1.0);
        jpeg.resize(jpeg.size() / 3);
        try {
            decodeJpeg(jpeg, "short.jpg");
            // libjpeg pads a truncated stream with an end marker and warns: a decoded image
            // is acceptable, an error must name the file.
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("short.jpg"), std::string::npos) << e.what();
        }
    }
    const std::vector<unsigned char> junk = {0xff, 0xd8, 0xff, 0x00, 0x01, 0x02};
    EXPECT_THROW(decodeJpeg(junk, "junk.jpg"), IoError);
}

TEST(Codecs, ExrRoundTripsThroughOpenCvBothWays) {
    const cv::Mat rgba = noise(21, 34, CV_32FC4, 3u);
    const std::vector<unsigned char> exr = encodeExr(rgba, {"R", "G", "B", "A"});
    const cv::Mat theirs = cv::imdecode(exr, cv::IMREAD_UNCHANGED);
    EXPECT_EQ(maxDifference(swapRedBlue(rgba), theirs), 0.0);
    EXPECT_EQ(maxDifference(decodeExr(exr, "ours.exr"), rgba), 0.0);
    // A depth map: one "Z" channel reads as gray with an opaque alpha.
    const cv::Mat depth = noise(5, 7, CV_32FC1, 4u);
    const cv::Mat gray = decodeExr(encodeExr(depth, {"Z"}), "depth.exr");
    std::vector<cv::Mat> planes;
    cv::split(gray, planes);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(maxDifference(planes[std::size_t(c)], depth), 0.0);
    EXPECT_EQ(cv::countNonZero(planes[3] != 1.0f), 0);
    std::vector<unsigned char> truncated(exr.begin(), exr.begin() + long(exr.size() / 2));
    EXPECT_THROW(decodeExr(truncated, "half.exr"), IoError);
    EXPECT_THROW(encodeExr(rgba, {"R", "G", "B"}), ValueError);
}

}  // namespace
}  // namespace vitreo::codecs
