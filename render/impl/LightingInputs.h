// The inputs every lighting shader shares (shaders/lights.glsl, shaders/volume_common.glsl):
// the gel's textures, the shadow maps and light volumes, and their uniforms.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Binds the gel's density and occupancy, every light slot's shadow map (with the raw and the
/// comparison sampler) and light volume, and the in-scatter and highlight volumes; a
/// placeholder wherever the frame has none.
void bindLightingTextures(const Frame& frame);

/// Makes `program` current and sets the lights' and the gel's uniforms.
void setLightingUniforms(ShaderProgram& program, const Frame& frame);

}  // namespace vitreo::render::impl
