// PNG through libpng: 8- and 16-bit gray, gray + alpha, RGB and RGBA, in R, G, B(, A) order.
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

namespace vitreo::codecs {

/// Encodes 1 to 4 channels of 8- or 16-bit samples (deflate level 1 with the Sub filter and
/// run-length matching: rendered frames are large flat areas, and writing them is on the
/// sequence's clock). Throws ValueError for another shape or type, IoError if libpng fails.
std::vector<unsigned char> encodePng(const cv::Mat& image);

/// Decodes as stored: 8 or 16 bits (fewer bits widened to 8, a palette expanded to RGB, a
/// transparent colour to an alpha channel), 1 to 4 channels. Throws IoError "`name`: ..." with
/// libpng's message for a file it cannot decode.
cv::Mat decodePng(std::span<const unsigned char> bytes, const std::string& name);

}  // namespace vitreo::codecs
