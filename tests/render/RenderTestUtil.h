// Helpers shared by the renderer tests: a context, analytic volumes, pixel statistics, PNGs.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "render/GlContext.h"
#include "render/Renderer.h"

namespace vitreo::render::test {

/// One OSMesa context per test binary (created on first use, on the main thread).
inline GlContext& sharedContext() {
    static std::unique_ptr<GlContext> ctx = createGlContext(GlBackend::OSMesa);
    return *ctx;
}

/// `name` in the build folder's test-output/ (created if missing).
inline std::string outputPath(const std::string& name) {
    const std::string dir = std::string(VITREO_BINARY_DIR) + "/test-output";
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
}

/// Alpha of pixel (x, y) of an 8-bit RGBA image, in [0, 1].
inline float alphaAt(const cv::Mat& img, int x, int y) {
    return img.at<cv::Vec4b>(y, x)[3] / 255.0f;
}

/// Writes an 8-bit RGBA frame as a PNG (OpenCV wants BGRA); false when it cannot.
inline bool writePng(const std::string& path, const cv::Mat& rgba) {
    cv::Mat bgra;
    cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
    return cv::imwrite(path, bgra);
}

/// A volume of `n` voxels along each axis of edge `voxelMm`, centred on the origin.
inline VolumeData centredVolume(const Eigen::Vector3i& n, float voxelMm, float value) {
    Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();
    worldFromIndex.scale(voxelMm);
    worldFromIndex.pretranslate(-0.5f * voxelMm * (n.cast<float>() - Eigen::Vector3f::Ones()));
    return VolumeData::filled(n, value, worldFromIndex);
}

}  // namespace vitreo::render::test
