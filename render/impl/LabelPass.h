// Pass 6, when asked for: the frame's labels (Renderer.h, PixelLabels) from the meshes it drew
// (shaders/labels.frag) and the gel's transmittance the march left.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Draws the label pass and reads it back with the gel's transmittance, rows top-down. Needs
/// the frame's shadow maps and its gel march done.
PixelLabels renderLabels(const Frame& frame);

}  // namespace vitreo::render::impl
