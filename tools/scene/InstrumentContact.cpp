#include "tools/scene/InstrumentContact.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

namespace vitreo {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

struct ShaftCoords {
    float u;               // along the axis from the tip (positive ahead of it)
    Eigen::Vector3f side;  // from the axis to p, perpendicular to it
};

ShaftCoords coordsOf(const Shaft& s, const Eigen::Vector3f& p) {
    const Eigen::Vector3f r = p - s.tip;
    const float u = r.dot(s.axis);
    return {u, r - u * s.axis};
}

// A unit vector perpendicular to the axis, fixed by the element's index.
Eigen::Vector3f sideFor(const Shaft& s, uint32_t element) {
    return Eigen::AngleAxisf(float(element % 16) * 0.3927f, s.axis) * s.axis.unitOrthogonal();
}

// Distance along unit direction v from p (inside) to where it leaves the shaft through its
// face or its side (the far end, outside the eye, is never reached).
float exitDistance(const Shaft& s, const ShaftCoords& c, const Eigen::Vector3f& v,
                   bool& throughFace) {
    const float va = v.dot(s.axis);
    const float tFace = va > 1e-6f ? (s.face - c.u) / va : kInf;
    const Eigen::Vector3f vp = v - va * s.axis;
    const float a = vp.squaredNorm();
    float tSide = kInf;
    if (a > 1e-12f) {
        const float b = 2 * c.side.dot(vp);
        const float cc = c.side.squaredNorm() - s.radius * s.radius;
        const float disc = std::max(b * b - 4 * a * cc, 0.0f);
        tSide = (-b + std::sqrt(disc)) / (2 * a);
    }
    throughFace = tFace <= tSide;
    return std::max(0.0f, std::min(tFace, tSide));
}

ContactPush nearestSurface(const Shaft& s, const ShaftCoords& c, const Eigen::Vector3f& p,
                           uint32_t element) {
    const float rho = c.side.norm();
    const float toFace = s.face - c.u, toSide = s.radius - rho;
    if (toFace < toSide) return {p + toFace * s.axis, s.axis};
    const Eigen::Vector3f out = rho > 1e-4f ? Eigen::Vector3f(c.side / rho) : sideFor(s, element);
    return {p - c.side + out * s.radius, out};
}

}  // namespace

bool insideShaft(const Shaft& s, const Eigen::Vector3f& p) {
    const ShaftCoords c = coordsOf(s, p);
    return c.u <= s.face && c.u >= -s.length && c.side.squaredNorm() < s.radius * s.radius;
}

ContactPush contactPush(const Shaft& now, const Shaft& before, const Eigen::Vector3f& p,
                        uint32_t element) {
    const ShaftCoords c = coordsOf(now, p);
    // The motion of the surface where p is: the shaft point at the same distance behind the
    // tip, now and a frame ago.
    const float along = std::min(c.u, 0.0f);
    const Eigen::Vector3f motion =
        (now.tip + along * now.axis) - (before.tip + along * before.axis);
    const float step = motion.norm();
    if (step > 1e-4f) {
        const Eigen::Vector3f v = motion / step;
        bool face = false;
        const float t = exitDistance(now, c, v, face);
        // Swept this frame: the surface came at most its own motion (and the clearance) over p.
        if (t <= step + 1.0f) {
            const Eigen::Vector3f target = p + t * v;
            if (face) return {target, now.axis};
            const Eigen::Vector3f side = coordsOf(now, target).side;
            const float rho = side.norm();
            return {target, rho > 1e-4f ? Eigen::Vector3f(side / rho) : sideFor(now, element)};
        }
    }
    return nearestSurface(now, c, p, element);
}

}  // namespace vitreo
