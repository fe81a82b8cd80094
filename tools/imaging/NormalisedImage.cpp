#include "tools/imaging/NormalisedImage.h"

#include <cstring>
#include <opencv2/core.hpp>

#include "core/Error.h"
#include "tools/common/ReadFile.h"
#include "tools/imaging/ImageFile.h"

namespace vitreo::diff {

Image decodeImage(std::span<const unsigned char> bytes, const std::string& name) {
    const cv::Mat m = decodeImageBytes(bytes, name);
    Image img;
    img.width = m.cols;
    img.height = m.rows;
    img.channels = m.channels();
    double scale = 1.0;
    switch (m.depth()) {
        case CV_8U:
            img.bitDepth = 8, scale = 1.0 / 255.0;
            break;
        case CV_16U:
            img.bitDepth = 16, scale = 1.0 / 65535.0;
            break;
        case CV_32F:
            img.bitDepth = 32;
            break;
        default:
            throw IoError("cannot read image '" + name + "': unsupported sample type");
    }
    cv::Mat f;
    m.convertTo(f, CV_MAKETYPE(CV_32F, img.channels), scale);
    img.values.resize(static_cast<std::size_t>(img.width) * img.height * img.channels);
    for (int y = 0; y < img.height; ++y)
        std::memcpy(img.values.data() + static_cast<std::size_t>(y) * img.width * img.channels,
                    f.ptr<float>(y), sizeof(float) * img.width * img.channels);
    return img;
}

Image readImage(const std::filesystem::path& file) {
    return decodeImage(readFileBytes(file), file.string());
}

std::vector<unsigned char> encodePng(int width, int height, int channels,
                                     std::span<const std::uint8_t> values) {
    if (channels < 1 || channels > 4 || width <= 0 || height <= 0 ||
        values.size() != static_cast<std::size_t>(width) * height * channels)
        throw ValueError("encodePng: size does not match the values");
    const cv::Mat image(height, width, CV_MAKETYPE(CV_8U, channels),
                        const_cast<std::uint8_t*>(values.data()));
    return encodePngBytes(image);
}

void requireSameShape(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.channels != b.channels || a.width <= 0 ||
        a.height <= 0)
        throw ValueError("image diff: images differ in shape (" + std::to_string(a.width) + "x" +
                         std::to_string(a.height) + "x" + std::to_string(a.channels) + " vs " +
                         std::to_string(b.width) + "x" + std::to_string(b.height) + "x" +
                         std::to_string(b.channels) + ")");
}

}  // namespace vitreo::diff
