// Separable filtering shared by SSIM (tools/imaging/Ssim.cpp) and FLIP (tools/imaging/Flip.cpp).
#pragma once

#include <opencv2/core.hpp>

namespace vitreo::diff::impl {

/// A normalised 1D Gaussian of 2 radius + 1 taps (CV_32F column).
cv::Mat gaussianKernel(int radius, double sigma);

/// `src` filtered by kx along rows and ky along columns, borders replicated, CV_32F.
cv::Mat separable(const cv::Mat& src, const cv::Mat& kx, const cv::Mat& ky);

}  // namespace vitreo::diff::impl
