#include "tools/studies/impl/Polygon.h"

#include <algorithm>
#include <opencv2/imgproc.hpp>

namespace vitreo::shadow_impl {

std::vector<cv::Point2f> hullOf(const std::vector<Eigen::Vector2d>& pts) {
    std::vector<cv::Point2f> in, out;
    in.reserve(pts.size());
    for (const Eigen::Vector2d& p : pts) in.emplace_back(float(p.x()), float(p.y()));
    if (in.size() >= 3) cv::convexHull(in, out);
    return out.size() >= 3 ? out : in;
}

bool insidePolygon(const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p) {
    return poly.size() >= 3 &&
           cv::pointPolygonTest(poly, cv::Point2f(float(p.x()), float(p.y())), false) >= 0;
}

Eigen::Vector2d closestOnOutline(const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p) {
    Eigen::Vector2d best = p;
    double bestD = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d a(poly[i].x, poly[i].y);
        const Eigen::Vector2d b(poly[(i + 1) % poly.size()].x, poly[(i + 1) % poly.size()].y);
        const Eigen::Vector2d ab = b - a;
        const double t =
            ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        const Eigen::Vector2d q = a + t * ab;
        if ((q - p).norm() < bestD) {
            bestD = (q - p).norm();
            best = q;
        }
    }
    return best;
}

PointPair polygonDistance(const std::vector<cv::Point2f>& p, const std::vector<cv::Point2f>& q) {
    PointPair best;
    for (const cv::Point2f& v : p) {
        const Eigen::Vector2d a(v.x, v.y);
        if (insidePolygon(q, a)) return {a, a, 0.0};
        const Eigen::Vector2d b = closestOnOutline(q, a);
        if ((b - a).norm() < best.distance) best = {a, b, (b - a).norm()};
    }
    for (const cv::Point2f& v : q) {
        const Eigen::Vector2d b(v.x, v.y);
        if (insidePolygon(p, b)) return {b, b, 0.0};
        const Eigen::Vector2d a = closestOnOutline(p, b);
        if ((b - a).norm() < best.distance) best = {a, b, (b - a).norm()};
    }
    return best;
}

}  // namespace vitreo::shadow_impl
