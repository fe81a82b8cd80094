#include "tools/imaging/ImageFile.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/Error.h"
#include "tools/common/AtomicFile.h"
#include "tools/common/FileExtension.h"
#include "tools/common/ReadFile.h"
#include "tools/common/StderrCapture.h"
#include "tools/imaging/ImageProbe.h"
#include "tools/imaging/Srgb.h"

namespace fs = std::filesystem;

namespace vitreo {

namespace {

// OpenCV's codecs take B, G, R(, A); this module's callers R, G, B(, A). The swap is its own
// inverse.
cv::Mat swapRedBlue(const cv::Mat& m) {
    cv::Mat out;
    if (m.channels() == 3)
        cv::cvtColor(m, out, cv::COLOR_BGR2RGB);
    else if (m.channels() == 4)
        cv::cvtColor(m, out, cv::COLOR_BGRA2RGBA);
    else
        out = m;
    return out;
}

// `bgr` encoded in the format of `extension` (".png", ".exr"); `name` for the errors.
std::vector<unsigned char> encode(const cv::Mat& bgr, const std::string& extension,
                                  const std::string& name) {
    std::vector<unsigned char> bytes;
    bool ok = false;
    try {
        ok = cv::imencode(extension, bgr, bytes);
    } catch (const cv::Exception& e) {
        throw IoError(name + ": cannot encode the image (" + e.err + ")");
    }
    if (!ok || bytes.empty()) throw IoError(name + ": cannot encode the image");
    return bytes;
}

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
    writeBytesAtomically(path, encode(swapRedBlue(samples), ext, name));
}

cv::Mat decodeImageBytes(std::span<const unsigned char> bytes, const std::string& name, int flags) {
    if (bytes.empty()) throw IoError("cannot read image '" + name + "': the file is empty");
    try {
        checkImageSize(bytes, name);
    } catch (const InputError& e) {
        throw IoError(std::string("cannot read image: ") + e.what());
    }
    checkPngIntegrity(bytes, "cannot read image '" + name + "'");
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8U,
                      const_cast<unsigned char*>(bytes.data()));
    cv::Mat m;
    // libpng and libjpeg print their complaints on stderr; they become part of the one line.
    StderrCapture capture;
    try {
        m = cv::imdecode(raw, flags);
    } catch (const cv::Exception&) {
        m.release();
    }
    const std::string said = capture.finish();
    if (m.empty() || m.dims != 2 || m.channels() < 1 || m.channels() > 4)
        throw IoError("cannot read image '" + name + "': not a decodable image" +
                      (said.empty() ? std::string() : " (the decoder said: " + said + ")"));
    return swapRedBlue(m);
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
    else
        throw IoError(path.string() + ": cannot read a gray + alpha image as RGBA");
    return rgba;
}

std::vector<unsigned char> encodePngBytes(const cv::Mat& image) {
    const int channels = image.channels();
    if (image.empty() || image.dims != 2 || (channels != 1 && channels != 3 && channels != 4) ||
        (image.depth() != CV_8U && image.depth() != CV_16U))
        throw ValueError(
            "encodePngBytes: expected a gray, RGB or RGBA image of 8- or 16-bit "
            "samples");
    return encode(swapRedBlue(image), ".png", "PNG image");
}

}  // namespace vitreo
