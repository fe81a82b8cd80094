// The GL objects a frame draws into and samples besides the scene's own data: the opaque,
// gel, encode and label framebuffers, one shadow map per light slot, the samplers, and 1-texel
// placeholders for inputs a frame does not have.
#pragma once

#include "render/impl/GlFunctions.h"
#include "render/impl/TextureUnits.h"

namespace vitreo::render {
struct RenderSettings;
}

namespace vitreo::render::impl {

struct FrameTargets {
    GLuint emptyVao = 0;  // the full-screen triangle's (vertices come from gl_VertexID)
    // opaqueVisibility: the first light's visibility on the first surface (the label pass's).
    GLuint opaqueFbo = 0, opaqueColor = 0, opaqueDepth = 0, opaqueVisibility = 0;
    // volumeSamples: the samples taken and the gel's own transmittance, per pixel.
    GLuint volumeFbo = 0, volumeColor = 0, volumeSamples = 0;
    GLuint labelFbo = 0, labelColor = 0, labelDepth = 0;  // Renderer::labels
    GLuint encodeFbo = 0, encodeColor = 0;
    GLuint shadowFbo[kMaxLights] = {}, shadowDepth[kMaxLights] = {};
    // A spot's soft shadow: one depth map per point of its disc, as the layers of a 2D array
    // texture (made for the slots that need one, ensureAreaShadowMaps); drawn through one
    // framebuffer, a layer at a time.
    GLuint areaShadow[kMaxLights] = {}, areaShadowFbo = 0;
    // Per tile of a spot's centre map, the nearest caster within the soft shadow's reach
    // (R32F; render/impl/ShadowPass.cpp).
    GLuint areaTiles[kMaxLights] = {};
    GLuint samplerRaw = 0, samplerCompare = 0;
    GLuint dummy3d = 0, dummyDepth = 0, dummy2d = 0, dummyDepthArray = 0;
};

/// Allocates the targets for settings.width x settings.height frames and shadow maps of
/// settings.shadowMapSize. Throws GlError when a framebuffer is incomplete.
FrameTargets createFrameTargets(const GlFunctions& gl, const RenderSettings& settings);

/// The edge of a spot's disc-point shadow maps: settings.shadowMapSize up to kMaxAreaShadowSize.
int areaShadowMapSize(const RenderSettings& settings);

/// Makes light slot `slot`'s array of settings.areaLightSamples shadow maps
/// (areaShadowMapSize square, 16-bit linear depth) and its tiles, unless it has them.
void ensureAreaShadowMaps(const GlFunctions& gl, FrameTargets& targets, int slot,
                          const RenderSettings& settings);

void destroyFrameTargets(const GlFunctions& gl, FrameTargets& targets);

}  // namespace vitreo::render::impl
