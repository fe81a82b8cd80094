// The light slots and texture units every program of the renderer agrees on.
#pragma once

#include "render/Light.h"

namespace vitreo::render::impl {

/// Light slots of the shaders (MAX_LIGHTS): every spot and directional light together.
constexpr int kMaxLights = Lights::kMaxSpotLights + Lights::kMaxDirectionalLights;

// Texture units, fixed per role (each sampler uniform has its own unit). The gel march's
// samplers come first: llvmpipe generates much slower code for high sampler units.
constexpr int kUnitOccupancy = 0, kUnitInScatter = 1, kUnitHighlight = 2, kUnitOpaqueColor = 3,
              kUnitOpaqueDepth = 4, kUnitLightVolume = 5,
              kUnitShadowDepth = kUnitLightVolume + kMaxLights,
              kUnitShadowCompare = kUnitShadowDepth + kMaxLights,
              kUnitMaterial = kUnitShadowCompare + kMaxLights, kUnitLinear = kUnitMaterial + 1,
              kUnitAreaShadow = kUnitLinear + 1, kUnitAreaTiles = kUnitAreaShadow + kMaxLights;

/// The image unit of the gel's density records (GpuVolume::densityRecords; DENSITY_RECORDS_UNIT
/// in the shaders). Units 0 and 1 are the compute passes' outputs.
constexpr int kImageDensityRecords = 2;

/// The most points of a lamp's disc whose shadow maps make its soft shadow
/// (RenderSettings::areaLightSamples; MAX_AREA_SAMPLES in the shaders).
constexpr int kMaxAreaSamples = 64;

/// The edge of those maps: the centre's (RenderSettings::shadowMapSize) up to this, so that a
/// lamp's maps stay within 64 x 1024^2 x 2 bytes (128 MiB; 64 MiB for the default 32 points).
/// Each point's hard edge is blurred over one of their texels, a small part of the penumbra
/// the 32 points spread it over.
constexpr int kMaxAreaShadowSize = 1024;

/// Edge in texels of the tiles of a spot's shadow map that say where its soft shadow can fall
/// (shaders/shadowtiles.comp; TILE in the shaders).
constexpr int kShadowTile = 16;

}  // namespace vitreo::render::impl
