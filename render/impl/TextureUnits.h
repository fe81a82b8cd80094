// The light slots and texture units every program of the renderer agrees on.
#pragma once

#include "render/Light.h"

namespace vitreo::render::impl {

/// Light slots of the shaders (MAX_LIGHTS): every spot and directional light together.
constexpr int kMaxLights = Lights::kMaxSpotLights + Lights::kMaxDirectionalLights;

// Texture units, fixed per role (each sampler uniform has its own unit). The gel march's
// samplers come first: llvmpipe generates much slower code for high sampler units.
constexpr int kUnitDensity = 0, kUnitOccupancy = 1, kUnitInScatter = 2, kUnitHighlight = 3,
              kUnitOpaqueColor = 4, kUnitOpaqueDepth = 5, kUnitLightVolume = 6,
              kUnitShadowDepth = kUnitLightVolume + kMaxLights,
              kUnitShadowCompare = kUnitShadowDepth + kMaxLights,
              kUnitMaterial = kUnitShadowCompare + kMaxLights, kUnitLinear = kUnitMaterial + 1;

}  // namespace vitreo::render::impl
