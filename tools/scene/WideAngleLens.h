// The wide-angle viewing system through which vitrectomy watches the retina: a contact or
// non-contact indirect lens (a field of about 100-130 degrees; scenes/README.md). The lens
// forms an inverted aerial image of the fundus and the microscope's inverter turns it upright
// again, so the image is upright, as the surgeon sees it.
//
// Its projection, an equidistant one: a direction at angle theta from the camera's axis and
// azimuth phi (from the camera's +x toward +y) lands at distance r = theta / theta_max * R from
// the image's centre, at that azimuth (+y up in the image), where R is the radius of the
// image's inscribed circle (half its height in landscape) and theta_max half the field. Pixels
// outside the circle see nothing. Image positions are continuous pixel coordinates from the
// top-left corner (pixel centres at +0.5), the centre at (width / 2, height / 2).
#pragma once

#include <Eigen/Core>
#include <optional>

namespace vitreo {

struct WideAngleLens {
    double fovDeg = 120;  // the field across the image's circle
    int width = 0, height = 0;

    double radiusPx() const;
    double halfFieldRad() const;
    /// The image position of a camera-space direction (the camera looks down -z, +y up);
    /// nullopt beyond the field.
    std::optional<Eigen::Vector2d> pixelOf(const Eigen::Vector3d& cameraDirection) const;
    /// The camera-space unit direction seen at an image position: the inverse of pixelOf;
    /// nullopt outside the circle.
    std::optional<Eigen::Vector3d> directionOf(const Eigen::Vector2d& px) const;
};

}  // namespace vitreo
