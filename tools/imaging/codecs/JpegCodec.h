// JPEG decoding through libjpeg (fundus photographs, reference images).
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <string>

namespace vitreo::codecs {

/// Decodes a baseline or progressive JPEG as 8-bit gray (1 channel) or R, G, B (3 channels).
/// Throws IoError "`name`: ..." with libjpeg's message for a file it cannot decode (CMYK
/// included).
cv::Mat decodeJpeg(std::span<const unsigned char> bytes, const std::string& name);

}  // namespace vitreo::codecs
