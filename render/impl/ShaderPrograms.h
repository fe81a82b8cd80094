// The renderer's GLSL programs, compiled once per Renderer, with their samplers on the units
// of render/impl/TextureUnits.h.
#pragma once

#include <memory>

#include "render/impl/ShaderProgram.h"
#include "render/impl/TextureUnits.h"

namespace vitreo::render::impl {

struct ShaderPrograms {
    /// Compiles every program; throws GlError naming the shader file with the driver's log.
    explicit ShaderPrograms(const GlFunctions& gl);

    std::unique_ptr<ShaderProgram> labels;  // mesh.vert + labels.frag
    std::unique_ptr<ShaderProgram> shadow;  // shadow.vert + shadow.frag
    /// fullscreen.vert + volume.frag: without the gel's gradient highlights, with them from
    /// their own texture, and with them as the in-scatter's alpha (one light).
    std::unique_ptr<ShaderProgram> volume, volumeHighlight, volumeHighlightInAlpha;
    std::unique_ptr<ShaderProgram> encode;       // fullscreen.vert + encode.frag
    std::unique_ptr<ShaderProgram> shadowTiles;  // shadowtiles.comp

    // Programs made for one number of lights or one light slot, each compiled on first use
    // (llvmpipe runs the code behind a branch on a uniform count for every invocation).

    /// mesh.vert + mesh.frag for `lights` lights; `visibility`: also writing the first light's
    /// visibility (the label pass's; most renders never ask for labels).
    ShaderProgram& mesh(const GlFunctions& gl, int lights, bool visibility);
    /// lightvolume.comp for light slot `slot`.
    ShaderProgram& lightVolume(const GlFunctions& gl, int slot);
    /// inscatter.comp for `lights` lights.
    ShaderProgram& inScatter(const GlFunctions& gl, int lights);

private:
    std::unique_ptr<ShaderProgram> mMesh[kMaxLights + 1][2];
    std::unique_ptr<ShaderProgram> mLightVolume[kMaxLights];
    std::unique_ptr<ShaderProgram> mInScatter[kMaxLights + 1];
};

}  // namespace vitreo::render::impl
