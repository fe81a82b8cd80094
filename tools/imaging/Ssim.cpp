// Per pixel, with Gaussian-weighted local means, variances and covariance (Wang et al. 2004):
//   SSIM = (2 mu_a mu_b + C1)(2 sigma_ab + C2) / ((mu_a^2 + mu_b^2 + C1)(sigma_a^2 + sigma_b^2 +
//   C2))
// C1 = (K1 L)^2, C2 = (K2 L)^2, K1 = 0.01, K2 = 0.03, L = 1 for values in [0, 1].
#include "tools/imaging/Ssim.h"

#include <algorithm>
#include <opencv2/core.hpp>

#include "tools/imaging/impl/Filtering.h"

namespace vitreo::diff {

namespace {

// The colour planes of an image as CV_32F matrices (views would need stride tricks; copies are
// cheap next to the filtering).
std::vector<cv::Mat> colourPlanes(const Image& img) {
    std::vector<cv::Mat> planes;
    for (int c = 0; c < img.colourChannels(); ++c) {
        cv::Mat m(img.height, img.width, CV_32F);
        for (int y = 0; y < img.height; ++y) {
            float* row = m.ptr<float>(y);
            for (int x = 0; x < img.width; ++x) row[x] = img.at(x, y, c);
        }
        planes.push_back(m);
    }
    return planes;
}

}  // namespace

double ssimPlane(const float* a, const float* b, int width, int height) {
    using impl::separable;
    // Smaller images get the largest window that fits, with the same sigma.
    const int r = std::max(0, std::min(5, (std::min(width, height) - 1) / 2));
    const cv::Mat k = impl::gaussianKernel(r, 1.5);
    const cv::Mat A(height, width, CV_32F, const_cast<float*>(a));
    const cv::Mat B(height, width, CV_32F, const_cast<float*>(b));
    const cv::Mat muA = separable(A, k, k), muB = separable(B, k, k);
    const cv::Mat aa = separable(A.mul(A), k, k), bb = separable(B.mul(B), k, k),
                  ab = separable(A.mul(B), k, k);
    constexpr double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    double total = 0;
    for (int y = r; y < height - r; ++y) {
        double row = 0;
        const float *ma = muA.ptr<float>(y), *mb = muB.ptr<float>(y), *saa = aa.ptr<float>(y),
                    *sbb = bb.ptr<float>(y), *sab = ab.ptr<float>(y);
        for (int x = r; x < width - r; ++x) {
            const double mua = ma[x], mub = mb[x];
            const double varA = saa[x] - mua * mua, varB = sbb[x] - mub * mub,
                         cov = sab[x] - mua * mub;
            row += ((2 * mua * mub + c1) * (2 * cov + c2)) /
                   ((mua * mua + mub * mub + c1) * (varA + varB + c2));
        }
        total += row;
    }
    const double count = static_cast<double>(width - 2 * r) * (height - 2 * r);
    return total / count;
}

double ssim(const Image& a, const Image& b) {
    requireSameShape(a, b);
    const std::vector<cv::Mat> pa = colourPlanes(a), pb = colourPlanes(b);
    double sum = 0;
    for (std::size_t c = 0; c < pa.size(); ++c)
        sum += ssimPlane(pa[c].ptr<float>(), pb[c].ptr<float>(), a.width, a.height);
    return sum / static_cast<double>(pa.size());
}

}  // namespace vitreo::diff
