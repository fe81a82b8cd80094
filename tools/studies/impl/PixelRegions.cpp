#include "tools/studies/impl/PixelRegions.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "tools/studies/impl/ShadowEdge.h"

namespace vitreo::shadow_impl {

int nearestComponent(const cv::Mat& mask, const Eigen::Vector2d& point, cv::Mat& labels) {
    const int count = cv::connectedComponents(mask, labels, 8, CV_32S);
    std::vector<int> area(std::size_t(count), 0);
    for (int r = 0; r < labels.rows; ++r)
        for (int c = 0; c < labels.cols; ++c) ++area[std::size_t(labels.at<int>(r, c))];
    int nearest = 0;
    double distance = std::numeric_limits<double>::infinity();
    for (int r = 0; r < labels.rows; ++r)
        for (int c = 0; c < labels.cols; ++c) {
            const int l = labels.at<int>(r, c);
            if (l == 0 || area[std::size_t(l)] < 10) continue;
            const double d = (pixelCentre(c, r) - point).norm();
            if (d < distance) distance = d, nearest = l;
        }
    return nearest;
}

Blob blobOf(const cv::Mat& labels, int label) {
    Blob b;
    for (int r = 0; r < labels.rows; ++r)
        for (int c = 0; c < labels.cols; ++c)
            if (labels.at<int>(r, c) == label) b.pixels.push_back(pixelCentre(c, r));
    if (b.pixels.empty()) return b;
    for (const auto& p : b.pixels) b.mean += p;
    b.mean /= double(b.pixels.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : b.pixels) cov += (p - b.mean) * (p - b.mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    b.axis = eig.eigenvectors().col(1).normalized();
    return b;
}

Eigen::Vector2d localAxis(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& centre,
                          double radius, const Eigen::Vector2d& fallback) {
    Eigen::Vector2d mean(0, 0);
    int n = 0;
    for (const auto& p : pts)
        if ((p - centre).norm() <= radius) mean += p, ++n;
    if (n < 5) return fallback;
    mean /= n;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts)
        if ((p - centre).norm() <= radius) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    return eig.eigenvectors().col(1).normalized();
}

std::optional<Eigen::Vector2d> centroidWithin(const std::vector<Eigen::Vector2d>& pts,
                                              const Eigen::Vector2d& centre, double radius) {
    Eigen::Vector2d sum(0, 0);
    int n = 0;
    for (const auto& p : pts)
        if ((p - centre).norm() <= radius) sum += p, ++n;
    if (n == 0) return std::nullopt;
    return sum / n;
}

Eigen::Vector2d extreme(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& dir) {
    Eigen::Vector2d best = pts.front();
    for (const auto& p : pts)
        if (p.dot(dir) < best.dot(dir)) best = p;
    return best;
}

std::vector<Eigen::Vector2d> boundaryNear(const cv::Mat& mask, const Eigen::Vector2d& c,
                                          double radius) {
    std::vector<Eigen::Vector2d> out;
    const int r0 = std::max(0, int(c.y() - radius - 1)),
              r1 = std::min(mask.rows - 1, int(c.y() + radius + 1));
    const int c0 = std::max(0, int(c.x() - radius - 1)),
              c1 = std::min(mask.cols - 1, int(c.x() + radius + 1));
    auto in = [&](int r, int col) {
        return r >= 0 && col >= 0 && r < mask.rows && col < mask.cols && mask.at<uint8_t>(r, col);
    };
    for (int r = r0; r <= r1; ++r)
        for (int col = c0; col <= c1; ++col) {
            if (!in(r, col)) continue;
            if (in(r - 1, col) && in(r + 1, col) && in(r, col - 1) && in(r, col + 1)) continue;
            const Eigen::Vector2d p = pixelCentre(col, r);
            if ((p - c).norm() <= radius) out.push_back(p);
        }
    return out;
}

}  // namespace vitreo::shadow_impl
