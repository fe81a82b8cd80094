// Contact between an instrument's shaft and the gel elements, in lattice index space. The
// shaft is a cylinder with a flat (blunt) tip: the 23G and 25G vitrectors and light pipes end
// in a flat face, their port on the side. An element the moving shaft sweeps over is pushed
// where the surface pushes it: along the surface's own motion (ahead of the tip when it
// advances, aside when the shaft moves sideways) to the point where it leaves the shaft;
// an element found inside without having been swept (the first frame, a shaft that turned)
// goes to the nearest point of the surface. Either way it ends on the surface with the
// surface's outward normal there, against which it is then held (see core/Relaxation.h,
// SlidingContact).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace vitreo {

struct Shaft {
    Eigen::Vector3f tip{0, 0, 0};
    Eigen::Vector3f axis{0, 0, 1};  ///< unit, from the handle toward the tip
    float length = 0;               ///< from the tip toward the handle
    float radius = 0;               ///< the outer radius plus the contact clearance
    float face = 0;                 ///< the contact clearance ahead of the tip's face
};

struct ContactPush {
    Eigen::Vector3f target;
    Eigen::Vector3f normal;  ///< outward, unit
};

/// Whether p lies inside the shaft (its clearance included).
bool insideShaft(const Shaft& shaft, const Eigen::Vector3f& p);

/// Where the surface of `now` pushes p, which lies inside it; `before` is the same shaft one
/// frame earlier (equal to `now` on the first frame). `element` picks a fixed direction for
/// an element exactly on the axis.
ContactPush contactPush(const Shaft& now, const Shaft& before, const Eigen::Vector3f& p,
                        uint32_t element);

}  // namespace vitreo
