// Pass 4: the gel ray-marched front to back over the opaque image (shaders/volume.frag),
// into the linear colour and sample-count targets.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Marches every pixel's ray up to the opaque depth; the lighting textures must be bound.
void marchVolume(const Frame& frame);

}  // namespace vitreo::render::impl
