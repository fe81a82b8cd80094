// Image files: the tools' one place that encodes and decodes images (PNG, JPEG and OpenEXR,
// through their reference libraries in codecs/) and writes them (atomically, through
// tools/common/AtomicFile.h). Colour is R, G, B(, A) everywhere here.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

namespace vitreo {

/// Writes an RGBA image: CV_8UC4 (sRGB) or CV_16UC4 to PNG; CV_32FC4 (linear) to EXR, or to
/// PNG after sRGB encoding (16 bit when `sixteenBit`; an 8-bit image is widened with
/// `sixteenBit`). The format follows the extension (.png, .exr). The folder must exist.
/// Throws ValueError for an image or extension it cannot write, IoError when the file cannot
/// be written; both name the file.
void writeImage(const std::filesystem::path& path, const cv::Mat& rgba, bool sixteenBit = false);

/// Reads an image file as RGBA: CV_8UC4 or CV_16UC4 for PNG and JPEG (gray and RGB gain an
/// opaque alpha), CV_32FC4 for EXR. Throws IoError naming the file when it cannot be read or
/// decoded.
cv::Mat readImageRgba(const std::filesystem::path& path);

/// Linear float RGBA (CV_32FC4) -> 8-bit sRGB RGBA (alpha stays linear). Throws ValueError for
/// another type.
cv::Mat linearToSrgb8(const cv::Mat& linearRgba);

/// Decodes a PNG, JPEG or OpenEXR image held in memory as stored: PNG's 8- or 16-bit samples
/// and 1 to 4 channels (gray, gray + alpha, RGB, RGBA), JPEG's 8-bit gray or RGB, OpenEXR's
/// float RGBA. `name` names the source in errors. Throws IoError when the bytes are empty,
/// larger than the image limits, or not a decodable image (with the decoder's own message).
cv::Mat decodeImageBytes(std::span<const unsigned char> bytes, const std::string& name);

/// decodeImageBytes reduced to 8-bit samples and `channels` (1: gray with Rec. 601 weights,
/// as a gray-scale read of most libraries; 3: R, G, B): 16 bits by rounding, an OpenEXR's
/// linear float by sRGB encoding, alpha dropped. Throws as decodeImageBytes.
cv::Mat decodeImage8(std::span<const unsigned char> bytes, const std::string& name, int channels);

/// Encodes a gray, RGB or RGBA image of 8- or 16-bit samples as PNG. Throws ValueError for
/// another shape or type, IoError when the encoder fails.
std::vector<unsigned char> encodePngBytes(const cv::Mat& image);

}  // namespace vitreo
