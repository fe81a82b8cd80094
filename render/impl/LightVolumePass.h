// Pass 2 (compute): per light, the gel's transmittance towards the lamp and the meshes'
// shadow at every light-volume voxel (shaders/lightvolume.comp); then the light scattered
// and reflected towards the eye there (shaders/inscatter.comp). Once per frame, so the gel
// march reads one texture per sample instead of marching towards every lamp.
#pragma once

#include "render/impl/Frame.h"

namespace vitreo::render::impl {

/// What the light volumes need: nothing (the last frame's hold), the voxels whose rays towards
/// a lamp cross the gel's changed voxels (GpuVolume::changed; the lights and casters as
/// before), or every voxel.
enum class LightVolumeWork { Reuse, Partial, Full };

/// Fills the light volumes as `work` says, then the in-scatter and highlight volumes as
/// `inScatterWork` says (Partial: the eye and the lights as before, the voxels that the
/// changed light voxels or the gel's change reach); nothing without a gel or lights.
void computeLightVolumes(const Frame& frame, LightVolumeWork work, LightVolumeWork inScatterWork);

}  // namespace vitreo::render::impl
