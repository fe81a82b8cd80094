// Allocation of the renderer's framebuffers, shadow maps, samplers and placeholder textures.
#include "render/impl/FrameTargets.h"

#include <algorithm>

#include "render/Renderer.h"
#include "render/impl/GlObjects.h"

namespace vitreo::render::impl {

namespace {

void createSamplers(const GlFunctions& gl, FrameTargets& t) {
    gl.GenSamplers(1, &t.samplerRaw);
    gl.SamplerParameteri(t.samplerRaw, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.SamplerParameteri(t.samplerRaw, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.SamplerParameteri(t.samplerRaw, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.SamplerParameteri(t.samplerRaw, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.GenSamplers(1, &t.samplerCompare);
    gl.SamplerParameteri(t.samplerCompare, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.SamplerParameteri(t.samplerCompare, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.SamplerParameteri(t.samplerCompare, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.SamplerParameteri(t.samplerCompare, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.SamplerParameteri(t.samplerCompare, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.SamplerParameteri(t.samplerCompare, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
}

// Placeholders so every sampler always reads a complete texture of its type: a 3D texel of
// ones, the far depth (nothing in front), a white 2D texel.
void createPlaceholders(const GlFunctions& gl, FrameTargets& t) {
    const float ones[4] = {1, 1, 1, 1}, farDepth = 1.0f;
    t.dummy3d = makeTexture3D(gl, GL_RGBA16F, {1, 1, 1}, GL_RGBA, GL_FLOAT, ones, GL_NEAREST);
    t.dummyDepth =
        makeTexture2D(gl, GL_DEPTH_COMPONENT32F, 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, 1, 1, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                  &farDepth);
    t.dummy2d = makeTexture2D(gl, GL_RGBA8, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, GL_NEAREST);
    const unsigned char white[4] = {255, 255, 255, 255};
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    gl.GenTextures(1, &t.dummyDepthArray);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, t.dummyDepthArray);
    gl.TexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_DEPTH_COMPONENT32F, 1, 1, 1, 0, GL_DEPTH_COMPONENT,
                  GL_FLOAT, &farDepth);
}

}  // namespace

FrameTargets createFrameTargets(const GlFunctions& gl, const RenderSettings& rs) {
    FrameTargets t;
    gl.GenVertexArrays(1, &t.emptyVao);
    const int w = rs.width, h = rs.height;
    t.opaqueColor = makeTexture2D(gl, GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, GL_NEAREST);
    t.opaqueDepth =
        makeTexture2D(gl, GL_DEPTH_COMPONENT32F, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
    t.opaqueVisibility = makeTexture2D(gl, GL_R32F, w, h, GL_RED, GL_FLOAT, GL_NEAREST);
    t.opaqueFbo = makeFbo(gl, {{GL_COLOR_ATTACHMENT0, t.opaqueColor},
                               {GL_COLOR_ATTACHMENT1, t.opaqueVisibility},
                               {GL_DEPTH_ATTACHMENT, t.opaqueDepth}});
    t.volumeColor = makeTexture2D(gl, GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, GL_NEAREST);
    t.volumeSamples = makeTexture2D(gl, GL_RG32F, w, h, GL_RG, GL_FLOAT, GL_NEAREST);
    t.volumeFbo = makeFbo(
        gl, {{GL_COLOR_ATTACHMENT0, t.volumeColor}, {GL_COLOR_ATTACHMENT1, t.volumeSamples}});
    t.encodeColor = makeTexture2D(gl, GL_RGBA8, w, h, GL_RGBA, GL_UNSIGNED_BYTE, GL_NEAREST);
    t.encodeFbo = makeFbo(gl, {{GL_COLOR_ATTACHMENT0, t.encodeColor}});
    t.labelColor = makeTexture2D(gl, GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, GL_NEAREST);
    t.labelDepth =
        makeTexture2D(gl, GL_DEPTH_COMPONENT32F, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
    t.labelFbo =
        makeFbo(gl, {{GL_COLOR_ATTACHMENT0, t.labelColor}, {GL_DEPTH_ATTACHMENT, t.labelDepth}});
    for (int i = 0; i < kMaxLights; ++i) {
        t.shadowDepth[i] =
            makeTexture2D(gl, GL_DEPTH_COMPONENT32F, rs.shadowMapSize, rs.shadowMapSize,
                          GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
        t.shadowFbo[i] = makeFbo(gl, {{GL_DEPTH_ATTACHMENT, t.shadowDepth[i]}});
    }
    gl.GenFramebuffers(1, &t.areaShadowFbo);
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    createSamplers(gl, t);
    createPlaceholders(gl, t);
    return t;
}

int areaShadowMapSize(const RenderSettings& rs) {
    return std::min(rs.shadowMapSize, kMaxAreaShadowSize);
}

void ensureAreaShadowMaps(const GlFunctions& gl, FrameTargets& t, int slot,
                          const RenderSettings& rs) {
    if (t.areaShadow[slot] != 0) return;
    gl.GenTextures(1, &t.areaShadow[slot]);
    gl.BindTexture(GL_TEXTURE_2D_ARRAY, t.areaShadow[slot]);
    // 16 bits of depth / far: steps of far / 65535, under a micrometre for an eye, far below
    // the lookups' bias (shaders/lights.glsl); half the memory of 32-bit floats.
    const int size = areaShadowMapSize(rs);
    gl.TexImage3D(GL_TEXTURE_2D_ARRAY, 0, GL_DEPTH_COMPONENT16, size, size, rs.areaLightSamples, 0,
                  GL_DEPTH_COMPONENT, GL_UNSIGNED_SHORT, nullptr);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    const int tiles = (rs.shadowMapSize + kShadowTile - 1) / kShadowTile;
    t.areaTiles[slot] = makeTexture2D(gl, GL_R32F, tiles, tiles, GL_RED, GL_FLOAT, GL_NEAREST);
}

void destroyFrameTargets(const GlFunctions& gl, FrameTargets& t) {
    GLuint tex[] = {t.opaqueColor,   t.opaqueDepth, t.opaqueVisibility, t.volumeColor,
                    t.volumeSamples, t.encodeColor, t.labelColor,       t.labelDepth,
                    t.dummy3d,       t.dummyDepth,  t.dummy2d,          t.dummyDepthArray};
    gl.DeleteTextures(sizeof tex / sizeof tex[0], tex);
    gl.DeleteTextures(kMaxLights, t.shadowDepth);
    gl.DeleteTextures(kMaxLights, t.areaShadow);
    gl.DeleteTextures(kMaxLights, t.areaTiles);
    GLuint fbo[] = {t.opaqueFbo, t.volumeFbo, t.encodeFbo, t.labelFbo, t.areaShadowFbo};
    gl.DeleteFramebuffers(5, fbo);
    gl.DeleteFramebuffers(kMaxLights, t.shadowFbo);
    GLuint samplers[] = {t.samplerRaw, t.samplerCompare};
    gl.DeleteSamplers(2, samplers);
    gl.DeleteVertexArrays(1, &t.emptyVao);
    t = FrameTargets{};
}

}  // namespace vitreo::render::impl
