// Perspective camera matrices (OpenGL conventions: camera looks along -z, clip z in [-w, w]).
#include "render/Camera.h"

#include <cmath>
#include <numbers>

#include "render/Error.h"

namespace vitreo::render {

Camera Camera::lookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                      const Eigen::Vector3f& up, float verticalFovDeg) {
    Camera c;
    c.eye = eye;
    c.target = target;
    c.up = up;
    c.verticalFovDeg = verticalFovDeg;
    return c;
}

Eigen::Affine3f Camera::worldFromCamera() const {
    if (!eye.allFinite() || !target.allFinite() || !up.allFinite())
        throw ValueError("camera: eye, target and up must be finite");
    const Eigen::Vector3f back = eye - target;
    if (back.norm() <= 0.0f) throw ValueError("camera: eye and target coincide");
    const Eigen::Vector3f z = back.normalized();
    const Eigen::Vector3f x = up.cross(z);
    if (x.norm() < 1e-6f * up.norm() || up.norm() == 0.0f)
        throw ValueError("camera: up is parallel to the view direction");
    Eigen::Affine3f worldFromCamera = Eigen::Affine3f::Identity();
    worldFromCamera.linear().col(0) = x.normalized();
    worldFromCamera.linear().col(1) = z.cross(x.normalized());
    worldFromCamera.linear().col(2) = z;
    worldFromCamera.translation() = eye;
    return worldFromCamera;
}

Eigen::Matrix4f Camera::clipFromCamera(float aspect) const {
    if (!(verticalFovDeg > 0.0f && verticalFovDeg < 180.0f))
        throw ValueError("camera: vertical field of view must be in (0, 180) degrees");
    if (!(nearMm > 0.0f && farMm > nearMm)) throw ValueError("camera: need 0 < near < far");
    const float f = 1.0f / std::tan(0.5f * verticalFovDeg * std::numbers::pi_v<float> / 180.0f);
    Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
    m(0, 0) = f / aspect;
    m(1, 1) = f;
    m(2, 2) = (farMm + nearMm) / (nearMm - farMm);
    m(2, 3) = 2.0f * farMm * nearMm / (nearMm - farMm);
    m(3, 2) = -1.0f;
    return m;
}

Eigen::Matrix4f Camera::clipFromWorld(float aspect) const {
    return clipFromCamera(aspect) * worldFromCamera().inverse(Eigen::Isometry).matrix();
}

float Camera::verticalFromHorizontalFov(float horizontalFovDeg, float aspect) {
    const float k = std::numbers::pi_v<float> / 180.0f;
    return 2.0f * std::atan(std::tan(0.5f * horizontalFovDeg * k) / aspect) / k;
}

}  // namespace vitreo::render
