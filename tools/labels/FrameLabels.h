// The ground truth of a rendered frame (`vitreo render --labels`): per view, the camera's
// intrinsics K and pose, each instrument's tip and the tip of its shadow in the world, on the
// retina and in the image, whether each is seen; and the label images: instance ids, the lamp's
// visibility on the surfaces seen and their depth. Everything comes from the geometry the
// renderer drew (render::PixelLabels) and the poses it drew it at. The files are described in
// scenes/README.md ("Labelled frames").
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "render/Camera.h"
#include "render/Renderer.h"
#include "tools/scene/Scene.h"

namespace vitreo {

/// The pinhole intrinsics of a render::Camera for a width x height image: square pixels, the
/// principal point at the image's centre. Pixel centres at +0.5, origin top left, v down:
/// (u, v, 1)^T ~ K (x, -y, -z)^T for a point (x, y, z) in the camera's frame (it looks down its
/// -z with +y up).
Eigen::Matrix3d intrinsicsOf(const render::Camera& camera, int width, int height);

/// One rendered view of a frame and its pixels' labels.
struct LabelledView {
    std::string name;  // "" for the camera, "left" / "right" for the stereo pair
    render::Camera camera;
    int width = 0, height = 0;
    render::PixelLabels pixels;
};

/// The labels' settings.
struct LabelSettings {
    /// The gel's opacity in front of a surface above which the mask adds LabelId::Gel.
    double gelOpacityThreshold = 0.5;
    /// A point counts as seen when the first surface along its pixel's ray lies at most this
    /// much (mm) in front of it: the meshes' facets, not other objects, lie that close.
    double occlusionToleranceMm = 0.25;
};

/// frame_NNNN.json's contents for the views of one frame at `poses`; `parameters` goes in as
/// "scene" after the frame's number and time (a dataset's drawn values).
nlohmann::json frameLabelsJson(const Scene& scene, const std::vector<PoseKey>& poses, int frame,
                               double timeS, const std::vector<LabelledView>& views,
                               const nlohmann::json& parameters, const LabelSettings& settings);

/// The mask: LabelId per pixel (CV_16UC1), plus LabelId::Gel where the gel is more opaque than
/// the threshold.
cv::Mat labelMask(const render::PixelLabels& pixels, const LabelSettings& settings);
/// The lamp's visibility, 0..65535 (CV_16UC1); 0 where no surface is seen.
cv::Mat shadowImage(const render::PixelLabels& pixels);

/// The label files of one view, named `stem` + "_mask.png", "_shadow.png" and "_depth.exr" in
/// `dir` (each written atomically).
void writeLabelImages(const std::filesystem::path& dir, const std::string& stem,
                      const render::PixelLabels& pixels, const LabelSettings& settings);

}  // namespace vitreo
