// The renderer's GLSL programs, compiled once per Renderer, with their samplers on the units
// of render/impl/TextureUnits.h.
#pragma once

#include <memory>

#include "render/impl/ShaderProgram.h"
#include "render/impl/TextureUnits.h"

namespace vitreo::render::impl {

/// How the gel march takes the gel's gradient highlights.
enum class GelHighlights {
    None = 0,
    OwnTexture = 1,      // from the highlight volume (two lamps or more)
    InScatterAlpha = 2,  // their size in the in-scatter's alpha (one lamp: one fetch for both)
};

struct ShaderPrograms {
    /// Compiles the programs below (the others on first use); throws GlError naming the shader
    /// file with the driver's log.
    explicit ShaderPrograms(const GlFunctions& gl);

    std::unique_ptr<ShaderProgram> labels;       // mesh.vert + labels.frag
    std::unique_ptr<ShaderProgram> shadow;       // shadow.vert + shadow.frag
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
    /// fullscreen.vert + volume.frag, the gel march, taking the gel's gradient highlights as
    /// `highlights` says (GEL_HIGHLIGHTS).
    ShaderProgram& volume(const GlFunctions& gl, GelHighlights highlights);

private:
    std::unique_ptr<ShaderProgram> mMesh[kMaxLights + 1][2];
    std::unique_ptr<ShaderProgram> mLightVolume[kMaxLights];
    std::unique_ptr<ShaderProgram> mInScatter[kMaxLights + 1];
    std::unique_ptr<ShaderProgram> mVolume[3];
};

}  // namespace vitreo::render::impl
