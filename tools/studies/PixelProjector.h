// World <-> pixel geometry of the shadow study: where a point of the eye lands in an image, and
// which point of the retina (the sphere of radius R about the eye's centre) a pixel sees.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <utility>

#include "render/Camera.h"
#include "tools/scene/WideAngleLens.h"

namespace vitreo {

/// World <-> pixel for one camera and image size. Pixel (column c, row r) covers
/// [c, c + 1) x [r, r + 1), rows top-down, so its centre is (c + 0.5, r + 0.5). With a
/// wide-angle lens the camera gives the position and axes and the lens the projection
/// (SceneRenderer::camera and ::lens), inverted exactly.
class PixelProjector {
public:
    PixelProjector(const render::Camera& camera, int width, int height,
                   std::optional<WideAngleLens> lens = std::nullopt);
    /// nullopt behind the camera.
    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& world) const;
    /// The point of the retina sphere (radius about the origin) seen through `px`: the far
    /// intersection of the camera ray, where the inner surface faces the camera.
    std::optional<Eigen::Vector3d> retinaPoint(const Eigen::Vector2d& px, double radiusMm) const;
    /// Geodesic distance (mm) on the retina between the points seen through two pixels.
    double retinaDistanceMm(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                            double radiusMm) const;
    /// Millimetres on the retina per pixel around `px` (mean over the two image axes).
    double mmPerPx(const Eigen::Vector2d& px, double radiusMm) const;
    /// The camera's centre of projection (world).
    Eigen::Vector3d cameraPosition() const { return mWorldFromCamera.translation(); }
    int width() const { return mWidth; }
    int height() const { return mHeight; }

private:
    /// The camera ray through `px`: origin and unit direction (world).
    std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> ray(const Eigen::Vector2d& px) const;

    Eigen::Matrix4d mClipFromWorld, mWorldFromClip;
    Eigen::Affine3d mWorldFromCamera;
    std::optional<WideAngleLens> mLens;
    int mWidth, mHeight;
};

/// Where the ray from `from` through `through` leaves the sphere of `radiusMm` about the origin
/// (`from` inside the sphere). nullopt when `from` is outside or the ray is degenerate.
std::optional<Eigen::Vector3d> rayExitSphere(const Eigen::Vector3d& from,
                                             const Eigen::Vector3d& through, double radiusMm);

}  // namespace vitreo
