// Draws a scene's frame: the eye's meshes, the instruments at their poses, the light pipe's
// lamp, the microscope light and the deformed gel, through vitreo_render.
#pragma once

#include "core/VdbGrids.h"

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "render/Renderer.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/Scene.h"
#include "tools/scene/WideAngleLens.h"

namespace vitreo {

class SceneRenderer {
public:
    SceneRenderer(const Scene& scene, render::GlBackend backend, int width, int height);
    ~SceneRenderer();

    /// Renders the gel `density` (may be null: meshes only) with the instruments at `poses`
    /// through the camera or one of its stereo views: 8-bit sRGB RGBA, or linear float RGBA
    /// when `linear` (for EXR files); and its labels (render::PixelLabels, ids as LabelId) when
    /// `labels` is given. Throws ValueError for labels through the wide-angle lens.
    render::Image renderFrame(const openvdb::FloatGrid* density, const std::vector<PoseKey>& poses,
                              double timeS, bool linear = false,
                              StereoView view = StereoView::Centre,
                              render::PixelLabels* labels = nullptr);
    const render::FrameStats& lastFrameStats() const { return mRenderer->lastFrameStats(); }

    /// The camera of a frame. For the wide-angle viewing system, the pinhole that renders the
    /// lens's field (a square image; renderFrame resamples it through lens()).
    render::Camera camera(double timeS, StereoView view = StereoView::Centre) const;
    /// The wide-angle lens at a time (nullopt for a perspective camera).
    std::optional<WideAngleLens> lens(double timeS) const;
    /// Switches for measurements (shadow studies render with and without): instruments cast
    /// shadows / are drawn at all.
    void setInstrumentShadows(bool enabled) { mInstrumentShadows = enabled; }
    void setInstrumentsVisible(bool visible) { mInstrumentsVisible = visible; }
    render::Renderer& renderer() { return *mRenderer; }
    /// The mesh of instrument `i` in its object frame (tip at the origin, shaft along +z).
    const render::Mesh& instrumentMesh(std::size_t i) const { return *mMeshes.instruments.at(i); }
    /// Rebuilds the eye's meshes from the scene, for callers that change its eye between frames
    /// (a dataset's fundus seed and pigmentation).
    void updateEye();
    /// Re-reads the gel's optics (/vitreous/optics) from the scene, for callers that change
    /// them between frames (shadow-study's density sweep).
    void updateGelOptics();

private:
    /// The lamps and the microscope's light at the given instrument poses (renderFrame adds
    /// the globe's interreflection, which needs the frame's meshes).
    render::Lights lights(const std::vector<PoseKey>& poses) const;

    /// The image through the lens: `square` (the pinhole's render of its field) resampled.
    render::Image throughLens(const render::Image& square, const WideAngleLens& lens);

    const Scene& mScene;
    int mWidth, mHeight;
    int mSquare = 0;  // the pinhole's image size for a wide-angle camera
    // Resampling maps of the lens per field of view (CV_32FC1 x and y into the square image).
    std::map<double, std::pair<cv::Mat, cv::Mat>> mLensMaps;
    std::unique_ptr<render::GlContext> mContext;
    std::unique_ptr<render::Renderer> mRenderer;
    EyeMeshes mMeshes;
    bool mInstrumentShadows = true;
    bool mInstrumentsVisible = true;
};

}  // namespace vitreo
