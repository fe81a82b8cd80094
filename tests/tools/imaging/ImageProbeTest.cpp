// Image sizes read from headers before decoding: every format the program reads reports the
// size an encoder wrote, and an image over the limits is refused without being decoded.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "core/Error.h"
#include "tools/imaging/ImageFile.h"
#include "tools/imaging/ImageProbe.h"

namespace vitreo {
namespace {

// A PNG signature and an IHDR chunk announcing `w` x `h`, then junk: what a hostile or
// truncated file looks like to a decoder.
std::vector<unsigned char> pngHeader(std::uint32_t w, std::uint32_t h) {
    std::vector<unsigned char> b = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n',
                                    0,    0,   0,   13,  'I',  'H',  'D',  'R'};
    for (std::uint32_t v : {w, h})
        for (int s = 24; s >= 0; s -= 8) b.push_back((unsigned char)(v >> s));
    b.insert(b.end(), {8, 6, 0, 0, 0, 1, 2, 3, 4});
    return b;
}

TEST(ImageProbe, ReadsTheSizeEncodersWrite) {
    const cv::Mat rgb(5, 7, CV_8UC3, cv::Scalar(10, 20, 30));
    for (const char* ext : {".png", ".jpg"}) {
        SCOPED_TRACE(ext);
        std::vector<unsigned char> bytes;
        ASSERT_TRUE(cv::imencode(ext, rgb, bytes));
        const auto size = probeImageSize(bytes);
        ASSERT_TRUE(size.has_value());
        EXPECT_EQ(size->width, 7);
        EXPECT_EQ(size->height, 5);
    }
    const std::filesystem::path exr =
        std::filesystem::path(VITREO_BINARY_DIR) / "test-output" / "probe.exr";
    std::filesystem::create_directories(exr.parent_path());
    writeImage(exr, cv::Mat(3, 11, CV_32FC4, cv::Scalar(0.5, 0.5, 0.5, 1)));
    std::vector<unsigned char> head(4096);
    {
        std::ifstream in(exr, std::ios::binary);
        in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
        head.resize(std::size_t(in.gcount()));
    }
    const auto size = probeImageSize(head);
    ASSERT_TRUE(size.has_value());
    EXPECT_EQ(size->width, 11);
    EXPECT_EQ(size->height, 3);
    EXPECT_FALSE(probeImageSize(std::vector<unsigned char>{'B', 'M', 1, 2}).has_value());
}

TEST(ImageProbe, RefusesAHugeImageBeforeDecodingIt) {
    const std::vector<unsigned char> huge = pngHeader(20000, 20000);
    const auto t0 = std::chrono::steady_clock::now();
    try {
        decodeImageBytes(huge, "huge.png");
        FAIL() << "no error";
    } catch (const IoError& e) {  // to `vitreo diff`, unreadable (exit code 4)
        EXPECT_NE(std::string(e.what()).find("huge.png: an image of 20000 x 20000 pixels"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
    EXPECT_NO_THROW(checkImageSize(pngHeader(4000, 3000), "ok.png"));
    EXPECT_THROW(checkImageSize(pngHeader(16385, 16), "wide.png"), InputError);
    EXPECT_THROW(checkImageSize(pngHeader(16384, 16384), "many.png"), InputError);
    EXPECT_THROW(checkImageSize(pngHeader(0, 16), "empty.png"), InputError);
}

// A truncated or bit-flipped PNG is refused with what is wrong before libpng sees it (libpng
// would print messages of its own beside vitreo's one line).
TEST(ImageProbe, TruncatedOrCorruptPngIsNamedBeforeDecoding) {
    std::vector<unsigned char> png;
    ASSERT_TRUE(cv::imencode(".png", cv::Mat(40, 30, CV_8UC3, cv::Scalar(1, 2, 3)), png));
    EXPECT_NO_THROW(checkPngIntegrity(png, "ok.png"));
    const std::vector<unsigned char> truncated(png.begin(), png.begin() + png.size() / 2);
    std::vector<unsigned char> flipped = png;
    flipped[flipped.size() / 2] ^= 0x10;  // inside the image data
    for (const auto& [bytes, expected] : {std::pair{truncated, std::string("truncated PNG")},
                                          std::pair{flipped, std::string("fails its CRC check")}}) {
        SCOPED_TRACE(expected);
        try {
            decodeImageBytes(bytes, "x.png");
            FAIL() << "no error";
        } catch (const IoError& e) {
            EXPECT_NE(std::string(e.what()).find("'x.png'"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace vitreo
