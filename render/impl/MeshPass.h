// Pass 3: the opaque meshes into the opaque colour and depth targets (shaders/mesh.frag:
// Blinn-Phong under the lamps with soft shadows from the lamps' discs, dimmed by the gel towards
// each lamp).
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Clears to the background and draws every mesh; the lighting textures must be bound.
void renderMeshes(const Frame& frame);

}  // namespace vitreo::render::impl
