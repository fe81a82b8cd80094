#include "tools/imaging/ImageFile.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/Error.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/FileExtension.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/ImageProbe.h"
#include "tools/imaging/Srgb.h"
#include "tools/imaging/codecs/ExrCodec.h"
#include "tools/imaging/codecs/JpegCodec.h"
#include "tools/imaging/codecs/PngCodec.h"

namespace fs = std::filesystem;

namespace vitreo {

namespace {

cv::Mat encodeSrgb(const cv::Mat& linear, int depth, const std::string& name) {
    if (linear.type() != CV_32FC4)
        throw ValueError(name + ": sRGB encoding needs a linear float RGBA image");
    const double scale = depth == CV_8U ? 255.0 : 65535.0;
    cv::Mat out(linear.size(), CV_MAKETYPE(depth, 4));
    for (int y = 0; y < linear.rows; ++y) {
        const cv::Vec4f* in = linear.ptr<cv::Vec4f>(y);
        for (int x = 0; x < linear.cols; ++x) {
            const cv::Vec4d v(linearToSrgb(in[x][0]), linearToSrgb(in[x][1]),
                              linearToSrgb(in[x][2]), std::clamp(in[x][3], 0.0f, 1.0f));
            for (int c = 0; c < 4; ++c) {
                const double q = std::round(v[c] * scale);
                if (depth == CV_8U)
                    out.ptr<uchar>(y)[4 * x + c] = static_cast<uchar>(q);
                else
                    out.ptr<ushort>(y)[4 * x + c] = static_cast<ushort>(q);
            }
        }
    }
    return out;
}

// What writeImage stores for `rgba` in a file of `ext`, still in R, G, B, A order.
cv::Mat samplesToWrite(const cv::Mat& rgba, const std::string& ext, bool sixteenBit,
                       const std::string& name) {
    if (ext == ".exr") {
        if (rgba.type() != CV_32FC4)
            throw ValueError(name + ": EXR needs a linear float image (renderLinear)");
        return rgba;
    }
    if (ext != ".png")
        throw ValueError(name + ": unsupported image format '" + ext + "' (use .png or .exr)");
    cv::Mat out;
    if (rgba.type() == CV_32FC4)
        out = encodeSrgb(rgba, sixteenBit ? CV_16U : CV_8U, name);
    else if (rgba.type() == CV_8UC4 && sixteenBit)
        rgba.convertTo(out, CV_16UC4, 257.0);
    else if (rgba.type() == CV_8UC4 || rgba.type() == CV_16UC4)
        out = rgba;
    else
        throw ValueError(name + ": unsupported image type for PNG");
    return out;
}

}  // namespace

cv::Mat linearToSrgb8(const cv::Mat& linearRgba) {
    return encodeSrgb(linearRgba, CV_8U, "linearToSrgb8");
}

void writeImage(const fs::path& path, const cv::Mat& rgba, bool sixteenBit) {
    const std::string name = path.string();
    if (rgba.empty() || rgba.channels() != 4)
        throw ValueError(name + ": nothing to write (expected a non-empty RGBA image)");
    const std::string ext = lowerExtension(path);
    const cv::Mat samples = samplesToWrite(rgba, ext, sixteenBit, name);
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw IoError(name + ": folder does not exist");
    try {
        writeBytesAtomically(path, ext == ".exr" ? codecs::encodeExr(samples, {"R", "G", "B", "A"})
                                                 : codecs::encodePng(samples));
    } catch (const ValueError& e) {
        throw ValueError(name + ": " + e.what());
    }
}

cv::Mat decodeImageBytes(std::span<const unsigned char> bytes, const std::string& name) {
    if (bytes.empty()) throw IoError("cannot read image '" + name + "': the file is empty");
    try {
        checkImageSize(bytes, name);
    } catch (const InputError& e) {
        throw IoError(std::string("cannot read image: ") + e.what());
    }
    checkPngIntegrity(bytes, "cannot read image '" + name + "'");
    const auto startsWith = [&](std::initializer_list<unsigned char> magic) {
        return bytes.size() >= magic.size() &&
               std::equal(magic.begin(), magic.end(), bytes.begin());
    };
    const std::string what = "cannot read image '" + name + "'";
    if (startsWith({0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}))
        return codecs::decodePng(bytes, what);
    if (startsWith({0xff, 0xd8, 0xff})) return codecs::decodeJpeg(bytes, what);
    if (startsWith({0x76, 0x2f, 0x31, 0x01})) return codecs::decodeExr(bytes, what);
    throw IoError(what + ": not a decodable image (expected PNG, JPEG or OpenEXR)");
}

cv::Mat decodeImage8(std::span<const unsigned char> bytes, const std::string& name, int channels) {
    if (channels != 1 && channels != 3) throw ValueError("decodeImage8: 1 or 3 channels");
    cv::Mat m = decodeImageBytes(bytes, name);
    if (m.depth() == CV_32F) m = linearToSrgb8(m);
    if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
    cv::Mat out;
    switch (m.channels() * 10 + channels) {
        case 11:
        case 33:
            out = m;
            break;
        case 13:
            cv::cvtColor(m, out, cv::COLOR_GRAY2RGB);
            break;
        case 21:
            cv::extractChannel(m, out, 0);
            break;
        case 23:
            cv::extractChannel(m, out, 0);
            cv::cvtColor(out, out, cv::COLOR_GRAY2RGB);
            break;
        case 31:
            cv::cvtColor(m, out, cv::COLOR_RGB2GRAY);
            break;
        case 41:
            cv::cvtColor(m, out, cv::COLOR_RGBA2GRAY);
            break;
        case 43:
            cv::cvtColor(m, out, cv::COLOR_RGBA2RGB);
            break;
    }
    return out;
}

cv::Mat readImageRgba(const fs::path& path) {
    const cv::Mat m = decodeImageBytes(readFileBytes(path), path.string());
    cv::Mat rgba;
    if (m.channels() == 4)
        rgba = m;
    else if (m.channels() == 3)
        cv::cvtColor(m, rgba, cv::COLOR_RGB2RGBA);
    else if (m.channels() == 1)
        cv::cvtColor(m, rgba, cv::COLOR_GRAY2RGBA);
    else {  // gray + alpha
        const cv::Mat from[] = {m};
        rgba.create(m.size(), CV_MAKETYPE(m.depth(), 4));
        const int pairs[] = {0, 0, 0, 1, 0, 2, 1, 3};
        cv::mixChannels(from, 1, &rgba, 1, pairs, 4);
    }
    return rgba;
}

std::vector<unsigned char> encodePngBytes(const cv::Mat& image) {
    const int channels = image.channels();
    if (channels == 2) throw ValueError("encodePngBytes: expected a gray, RGB or RGBA image");
    return codecs::encodePng(image);
}

}  // namespace vitreo
