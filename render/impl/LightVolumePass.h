// Pass 2 (compute): per light, the gel's transmittance towards the lamp and the meshes'
// shadow at every light-volume voxel (shaders/lightvolume.comp); then, where the gel has
// highlights, the light reflected towards the eye there (shaders/highlight.comp). Once per
// frame, so the gel march reads a texture per lamp and sample instead of marching towards it.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Fills the light and highlight volumes; nothing without a gel or lights.
void computeLightVolumes(const Frame& frame);

}  // namespace vitreo::render::impl
