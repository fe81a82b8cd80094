// One image from a stereo pair (`render --stereo-layout`): side by side, or a red-cyan
// anaglyph for red-cyan glasses.
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace vitreo {

enum class StereoLayout { Pair, SideBySide, Anaglyph };

/// "side-by-side" or "anaglyph"; throws UsageError naming `option` otherwise.
StereoLayout parseStereoLayout(const std::string& text, const std::string& option);

/// The pair in one image: SideBySide puts the left view on the left and the right on the
/// right (twice as wide: the input of most 3D displays); Anaglyph takes red from the left view
/// and green and blue from the right, alpha the larger of the two, for red (left) and cyan
/// (right) glasses. RGBA of any depth; throws ValueError for views of other sizes or types.
cv::Mat composeStereo(const cv::Mat& left, const cv::Mat& right, StereoLayout layout);

}  // namespace vitreo
