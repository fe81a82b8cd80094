// Pass 6, when asked for: the frame's labels (Renderer.h, PixelLabels) from the meshes it drew
// (shaders/labels.frag), the first light's visibility the mesh pass shaded them with and the
// gel's transmittance the march left.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Draws the label pass and reads it back with the visibility and the gel's transmittance, rows
/// top-down. Needs the frame's mesh pass (with Frame::labels) and its gel march done.
PixelLabels renderLabels(const Frame& frame);

}  // namespace vitreo::render::impl
