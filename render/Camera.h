// A perspective pinhole camera in world millimetres (looks along its -z axis, OpenGL style).
#pragma once

#include <Eigen/Geometry>

namespace vitreo::render {

struct Camera {
    Eigen::Vector3f eye{0.0f, 0.0f, 10.0f};
    Eigen::Vector3f target{0.0f, 0.0f, 0.0f};
    Eigen::Vector3f up{0.0f, 1.0f, 0.0f};
    float verticalFovDeg = 40.0f;
    float nearMm = 0.1f;
    float farMm = 1000.0f;

    static Camera lookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                         const Eigen::Vector3f& up, float verticalFovDeg);

    /// Camera axes and position in the world; throws ValueError for a degenerate camera
    /// (eye == target, up parallel to the view direction, non-finite values).
    Eigen::Affine3f worldFromCamera() const;
    Eigen::Matrix4f clipFromCamera(float aspect) const;
    Eigen::Matrix4f clipFromWorld(float aspect) const;

    /// Vertical field of view that gives `horizontalFovDeg` across an image of `aspect` = w/h.
    static float verticalFromHorizontalFov(float horizontalFovDeg, float aspect);
};

}  // namespace vitreo::render
