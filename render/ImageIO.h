// Writes rendered images through OpenCV, atomically (a temporary name in the same folder, then
// rename), so a reader never sees half a file.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vitreo::render {

/// Writes an RGBA image: CV_8UC4 (sRGB) or CV_16UC4 to PNG; CV_32FC4 (linear) to EXR, or to
/// PNG after sRGB encoding (16 bit when `sixteenBit`). The format follows the extension
/// (.png, .exr). Throws RenderError naming the file.
void writeImage(const std::string& path, const cv::Mat& rgba, bool sixteenBit = false);

/// Reads a PNG as CV_8UC4 / CV_16UC4 RGBA (tests, comparisons). Throws RenderError.
cv::Mat readImageRgba(const std::string& path);

/// Linear float RGBA -> 8-bit sRGB RGBA (alpha stays linear).
cv::Mat linearToSrgb8(const cv::Mat& linearRgba);

}  // namespace vitreo::render
