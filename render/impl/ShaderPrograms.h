// The renderer's GLSL programs, compiled once per Renderer, with their samplers on the units
// of render/impl/TextureUnits.h.
#pragma once

#include <memory>

#include "render/impl/ShaderProgram.h"

namespace vitreo::render::impl {

struct ShaderPrograms {
    /// Compiles every program; throws GlError naming the shader file with the driver's log.
    explicit ShaderPrograms(const GlFunctions& gl);

    std::unique_ptr<ShaderProgram> mesh;    // mesh.vert + mesh.frag
    std::unique_ptr<ShaderProgram> labels;  // mesh.vert + labels.frag
    std::unique_ptr<ShaderProgram> shadow;  // shadow.vert + shadow.frag
    /// fullscreen.vert + volume.frag, without and with the gel's gradient highlights.
    std::unique_ptr<ShaderProgram> volume, volumeHighlight;
    std::unique_ptr<ShaderProgram> encode;       // fullscreen.vert + encode.frag
    std::unique_ptr<ShaderProgram> lightVolume;  // lightvolume.comp
    std::unique_ptr<ShaderProgram> inScatter;    // inscatter.comp
    std::unique_ptr<ShaderProgram> shadowTiles;  // shadowtiles.comp

    /// mesh.vert + mesh.frag that also writes the first light's visibility (the label pass's),
    /// compiled on first use: most renders never ask for labels.
    ShaderProgram& meshWithVisibility(const GlFunctions& gl);

private:
    std::unique_ptr<ShaderProgram> mMeshWithVisibility;
};

}  // namespace vitreo::render::impl
