#include "tools/imaging/impl/Filtering.h"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace vitreo::diff::impl {

cv::Mat gaussianKernel(int radius, double sigma) {
    cv::Mat k(2 * radius + 1, 1, CV_32F);
    double sum = 0;
    for (int i = -radius; i <= radius; ++i) sum += std::exp(-(i * i) / (2 * sigma * sigma));
    for (int i = -radius; i <= radius; ++i)
        k.at<float>(i + radius) =
            static_cast<float>(std::exp(-(i * i) / (2 * sigma * sigma)) / sum);
    return k;
}

cv::Mat separable(const cv::Mat& src, const cv::Mat& kx, const cv::Mat& ky) {
    cv::Mat dst;
    cv::sepFilter2D(src, dst, CV_32F, kx, ky, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    return dst;
}

}  // namespace vitreo::diff::impl
