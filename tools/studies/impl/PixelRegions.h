// Regions of pixels for the shadow measurement: the connected component of a mask nearest a
// point, its pixels and principal axis, its ends and its boundary.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace vitreo::shadow_impl {

/// Labels the 8-connected components of `mask` into `labels` and returns the label of the
/// component with a pixel nearest `point`, among those of at least 10 pixels (smaller ones are
/// speckle), or 0 when there is none.
int nearestComponent(const cv::Mat& mask, const Eigen::Vector2d& point, cv::Mat& labels);

/// The pixel centres of one connected component, their mean and principal axis.
struct Blob {
    std::vector<Eigen::Vector2d> pixels;
    Eigen::Vector2d mean{0, 0}, axis{1, 0};
};
Blob blobOf(const cv::Mat& labels, int label);

/// The principal axis of the points within `radius` of `centre`; `fallback` for fewer than 5.
Eigen::Vector2d localAxis(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& centre,
                          double radius, const Eigen::Vector2d& fallback);

/// The centroid of the points within `radius` of `centre`; nullopt where there are none.
std::optional<Eigen::Vector2d> centroidWithin(const std::vector<Eigen::Vector2d>& pts,
                                              const Eigen::Vector2d& centre, double radius);

/// The extreme point of `pts` along -dir (the end the direction points away from).
Eigen::Vector2d extreme(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& dir);

/// Pixel centres of `mask` (CV_8U, non-zero = in) with a 4-neighbour outside it, within
/// `radius` of `c`.
std::vector<Eigen::Vector2d> boundaryNear(const cv::Mat& mask, const Eigen::Vector2d& c,
                                          double radius);

}  // namespace vitreo::shadow_impl
