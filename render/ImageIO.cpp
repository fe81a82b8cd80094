// Atomic image writes through OpenCV (OpenCV wants BGRA; the renderer speaks RGBA).
#include "render/ImageIO.h"

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <system_error>

#include "render/Error.h"

namespace vitreo::render {

namespace {

float srgbEncode(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

cv::Mat linearToSrgb(const cv::Mat& linear, int depth) {
    CV_Assert(linear.type() == CV_32FC4);
    const double scale = depth == CV_8U ? 255.0 : 65535.0;
    cv::Mat out(linear.size(), CV_MAKETYPE(depth, 4));
    for (int y = 0; y < linear.rows; ++y) {
        const cv::Vec4f* in = linear.ptr<cv::Vec4f>(y);
        for (int x = 0; x < linear.cols; ++x) {
            cv::Vec4d v(srgbEncode(in[x][0]), srgbEncode(in[x][1]), srgbEncode(in[x][2]),
                        std::clamp(in[x][3], 0.0f, 1.0f));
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

}  // namespace

cv::Mat linearToSrgb8(const cv::Mat& linearRgba) {
    return linearToSrgb(linearRgba, CV_8U);
}

void writeImage(const std::string& path, const cv::Mat& rgba, bool sixteenBit) {
    namespace fs = std::filesystem;
    if (rgba.empty() || rgba.channels() != 4)
        throw RenderError(path + ": nothing to write (expected a non-empty RGBA image)");
    std::string ext = fs::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    cv::Mat out;
    if (ext == ".exr") {
        if (rgba.type() != CV_32FC4)
            throw RenderError(path + ": EXR needs a linear float image (renderLinear)");
        out = rgba;
    } else if (ext == ".png") {
        if (rgba.type() == CV_32FC4)
            out = linearToSrgb(rgba, sixteenBit ? CV_16U : CV_8U);
        else if (rgba.type() == CV_8UC4 && sixteenBit)
            rgba.convertTo(out, CV_16UC4, 257.0);
        else if (rgba.type() == CV_8UC4 || rgba.type() == CV_16UC4)
            out = rgba;
        else
            throw RenderError(path + ": unsupported image type for PNG");
    } else {
        throw RenderError(path + ": unsupported image format '" + ext + "' (use .png or .exr)");
    }
    cv::Mat bgra;
    cv::cvtColor(out, bgra, cv::COLOR_RGBA2BGRA);
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    if (!fs::is_directory(dir)) throw RenderError(path + ": folder does not exist");
    // Same folder, so the rename is atomic; the extension stays so OpenCV picks the codec.
    const fs::path temp =
        dir / ("." + target.stem().string() + ".tmp" + std::to_string(::getpid()) + ext);
    bool ok = false;
    try {
        ok = cv::imwrite(temp.string(), bgra);
    } catch (const cv::Exception& e) {
        std::error_code ec;
        fs::remove(temp, ec);
        throw RenderError(path + ": cannot write (" + e.what() + ")");
    }
    if (!ok) {
        std::error_code ec;
        fs::remove(temp, ec);
        throw RenderError(path + ": cannot write the image");
    }
    std::error_code ec;
    fs::rename(temp, target, ec);
    if (ec) {
        fs::remove(temp, ec);
        throw RenderError(path + ": cannot move the image into place (" + ec.message() + ")");
    }
}

cv::Mat readImageRgba(const std::string& path) {
    cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (img.empty()) throw RenderError(path + ": cannot read the image");
    cv::Mat rgba;
    if (img.channels() == 4)
        cv::cvtColor(img, rgba, cv::COLOR_BGRA2RGBA);
    else if (img.channels() == 3)
        cv::cvtColor(img, rgba, cv::COLOR_BGR2RGBA);
    else
        cv::cvtColor(img, rgba, cv::COLOR_GRAY2RGBA);
    return rgba;
}

}  // namespace vitreo::render
