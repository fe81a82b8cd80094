// Pass 1: a depth map per shadow-casting light over the shadow-casting meshes (linear depth,
// read by the PCSS of shaders/lights.glsl).
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Fits every light's shadow frustum around the meshes and the gel, and renders the maps of
/// the lights that cast shadows when some mesh casts one (GpuLight::shadowed).
void renderShadowMaps(Frame& frame);

}  // namespace vitreo::render::impl
