// Draws a scene's frame: the eye's meshes, the instruments at their poses, the light pipe's
// lamp, the microscope light and the deformed gel, through vitreo_render.
#pragma once

#include "core/VdbGrids.h"

#include <memory>
#include <vector>

#include "render/Renderer.h"
#include "tools/scene/EyeModel.h"
#include "tools/scene/Scene.h"

namespace vitreo {

class SceneRenderer {
public:
    SceneRenderer(const Scene& scene, render::GlBackend backend, int width, int height);
    ~SceneRenderer();

    /// Renders the gel `density` (may be null: meshes only) with the instruments at `poses`
    /// through the camera or one of its stereo views: 8-bit sRGB RGBA, or linear float RGBA
    /// when `linear` (for EXR files).
    render::Image renderFrame(const openvdb::FloatGrid* density, const std::vector<PoseKey>& poses,
                              double timeS, bool linear = false,
                              StereoView view = StereoView::Centre);
    const render::FrameStats& lastFrameStats() const { return mRenderer->lastFrameStats(); }

    render::Camera camera(double timeS, StereoView view = StereoView::Centre) const;
    /// Switches for measurements (shadow studies render with and without): instruments cast
    /// shadows / are drawn at all.
    void setInstrumentShadows(bool enabled) { mInstrumentShadows = enabled; }
    void setInstrumentsVisible(bool visible) { mInstrumentsVisible = visible; }
    render::Renderer& renderer() { return *mRenderer; }
    /// The mesh of instrument `i` in its object frame (tip at the origin, shaft along +z).
    const render::Mesh& instrumentMesh(std::size_t i) const { return *mMeshes.instruments.at(i); }
    /// Re-reads the gel's optics (/vitreous/optics) from the scene, for callers that change
    /// them between frames (shadow-study's density sweep).
    void updateGelOptics();

private:
    /// The lamps and the microscope's light at the given instrument poses (renderFrame adds
    /// the globe's interreflection, which needs the frame's meshes).
    render::Lights lights(const std::vector<PoseKey>& poses) const;

    const Scene& mScene;
    int mWidth, mHeight;
    std::unique_ptr<render::GlContext> mContext;
    std::unique_ptr<render::Renderer> mRenderer;
    EyeMeshes mMeshes;
    bool mInstrumentShadows = true;
    bool mInstrumentsVisible = true;
};

}  // namespace vitreo
