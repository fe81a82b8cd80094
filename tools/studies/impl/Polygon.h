// Convex polygons in pixel space for the shadow prediction: the outlines of the instrument's
// silhouette and of its shadows, and the closest pair between two of them.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

namespace vitreo::shadow_impl {

/// The convex hull of `pts` (the points themselves when fewer than 3).
std::vector<cv::Point2f> hullOf(const std::vector<Eigen::Vector2d>& pts);

/// Whether `p` lies inside or on `poly` (never for fewer than 3 vertices).
bool insidePolygon(const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p);

/// The closest point of a polygon's outline to `p`.
Eigen::Vector2d closestOnOutline(const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p);

struct PointPair {
    Eigen::Vector2d a{0, 0}, b{0, 0};
    double distance = std::numeric_limits<double>::infinity();
};

/// The closest pair between two convex polygons, a on `p` and b on `q` (distance 0 when they
/// overlap).
PointPair polygonDistance(const std::vector<cv::Point2f>& p, const std::vector<cv::Point2f>& q);

}  // namespace vitreo::shadow_impl
