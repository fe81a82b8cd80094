// Pass 2 (compute): per light, the gel's transmittance towards the lamp and the meshes'
// shadow at every light-volume voxel (shaders/lightvolume.comp); then the light scattered
// and reflected towards the eye there (shaders/inscatter.comp). Once per frame, so the gel
// march reads one texture per sample instead of marching towards every lamp.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// Fills the light, in-scatter and highlight volumes; nothing without a gel or lights.
/// Fills the light volumes (when `march`; false: the last frame's still hold) and the
/// in-scatter volume.
void computeLightVolumes(const Frame& frame, bool march);

}  // namespace vitreo::render::impl
