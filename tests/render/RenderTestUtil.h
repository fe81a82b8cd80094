// Helpers shared by the renderer tests: a context, analytic volumes, pixel statistics.
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <opencv2/core.hpp>

#include "render/GlContext.h"
#include "render/Renderer.h"

namespace vitreo::render::test {

/// One OSMesa context per test binary (created on first use, on the main thread).
inline GlContext& sharedContext() {
    static std::unique_ptr<GlContext> ctx = createGlContext(GlBackend::OSMesa);
    return *ctx;
}

/// Alpha of pixel (x, y) of an 8-bit RGBA image, in [0, 1].
inline float alphaAt(const cv::Mat& img, int x, int y) {
    return img.at<cv::Vec4b>(y, x)[3] / 255.0f;
}

/// A volume of `n` voxels along each axis of edge `voxelMm`, centred on the origin.
inline VolumeData centredVolume(const Eigen::Vector3i& n, float voxelMm, float value) {
    Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();
    worldFromIndex.scale(voxelMm);
    worldFromIndex.pretranslate(-0.5f * voxelMm * (n.cast<float>() - Eigen::Vector3f::Ones()));
    return VolumeData::filled(n, value, worldFromIndex);
}

}  // namespace vitreo::render::test
