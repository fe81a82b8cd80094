// OpenEXR through the OpenEXR library: 32-bit float channels, zip-compressed scan lines.
#pragma once

#include <opencv2/core.hpp>
#include <span>
#include <string>
#include <vector>

namespace vitreo::codecs {

/// Encodes a float image (CV_32FC(n)) whose n channels take the names `channels` ("R", "G",
/// "B", "A" for colour; "Z" for depth, as the format's conventions have it). Throws ValueError
/// for another type or a count that does not match, IoError if the library fails.
std::vector<unsigned char> encodeExr(const cv::Mat& image,
                                     const std::vector<std::string>& channels);

/// Decodes R, G, B and A as linear float RGBA (CV_32FC4): colour missing from the file reads
/// 0, alpha 1; a file with only a "Y" or "Z" channel reads as gray. Throws IoError "`name`:
/// ..." with the library's message for a file it cannot decode or one larger than the image
/// limits (ImageProbe.h).
cv::Mat decodeExr(std::span<const unsigned char> bytes, const std::string& name);

}  // namespace vitreo::codecs
