// Pass 1: a depth map per shadow-casting light over the shadow-casting meshes (linear depth,
// read by the PCSS of shaders/lights.glsl).
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Fits every light's shadow frustum around the meshes and the gel, and renders the maps of
/// the lights that cast shadows when some mesh casts one (GpuLight::shadowed).
/// Fits every light's shadow frustum to the scene; draws the shadow maps when `draw` (false:
/// the maps of the last frame still hold for these casters and lights).
void renderShadowMaps(Frame& frame, bool draw);

}  // namespace vitreo::render::impl
