#include "tools/imaging/StereoLayout.h"

#include <opencv2/core.hpp>

#include "core/Error.h"

namespace vitreo {

StereoLayout parseStereoLayout(const std::string& text, const std::string& option) {
    if (text == "side-by-side") return StereoLayout::SideBySide;
    if (text == "anaglyph") return StereoLayout::Anaglyph;
    throw UsageError(option + ": expected side-by-side or anaglyph, got '" + text + "'");
}

namespace {

void checkPair(const cv::Mat& left, const cv::Mat& right) {
    if (left.size() != right.size() || left.type() != right.type() || left.channels() != 4)
        throw ValueError("stereo pair: two RGBA images of one size and type expected");
}

cv::Mat sideBySide(const cv::Mat& left, const cv::Mat& right) {
    checkPair(left, right);
    cv::Mat out;
    cv::hconcat(left, right, out);
    return out;
}

cv::Mat anaglyph(const cv::Mat& left, const cv::Mat& right) {
    checkPair(left, right);
    cv::Mat out(left.size(), left.type());
    const cv::Mat in[] = {left, right};
    // R from the left; G, B from the right; alpha below.
    const int pairs[] = {0, 0, 5, 1, 6, 2};
    cv::mixChannels(in, 2, &out, 1, pairs, 3);
    cv::Mat alphaLeft, alphaRight, alpha;
    cv::extractChannel(left, alphaLeft, 3);
    cv::extractChannel(right, alphaRight, 3);
    cv::max(alphaLeft, alphaRight, alpha);
    cv::insertChannel(alpha, out, 3);
    return out;
}

}  // namespace

cv::Mat composeStereo(const cv::Mat& left, const cv::Mat& right, StereoLayout layout) {
    return layout == StereoLayout::Anaglyph ? anaglyph(left, right) : sideBySide(left, right);
}

}  // namespace vitreo
