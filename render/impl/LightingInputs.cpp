// Binding the shared lighting inputs and setting their uniforms.
#include "render/impl/LightingInputs.h"

#include <algorithm>
#include <numbers>
#include <string>
#include <vector>

#include "render/impl/GlObjects.h"
#include "render/impl/ShadowPass.h"

namespace vitreo::render::impl {

void bindLightingTextures(const Frame& f) {
    const GlFunctions& gl = f.gl;
    const FrameTargets& t = f.targets;
    const GpuVolume& v = f.volume;
    // Read only where the gel is present (uHasVolume), so no placeholder is bound without it.
    if (v.present)
        gl.BindImageTexture(kImageDensityRecords, v.densityRecords, 0, GL_TRUE, 0, GL_READ_ONLY,
                            GL_RGBA32F);
    bindTexture(gl, kUnitOccupancy, GL_TEXTURE_3D, v.present ? v.occupancy : t.dummy3d);
    for (int i = 0; i < kMaxLights; ++i) {
        const bool sh = i < int(f.lights.size()) && f.lights[i].shadowed;
        bindTexture(gl, kUnitShadowDepth + i, GL_TEXTURE_2D, sh ? t.shadowDepth[i] : t.dummyDepth);
        gl.BindSampler(kUnitShadowDepth + i, t.samplerRaw);
        bindTexture(gl, kUnitShadowCompare + i, GL_TEXTURE_2D,
                    sh ? t.shadowDepth[i] : t.dummyDepth);
        gl.BindSampler(kUnitShadowCompare + i, t.samplerCompare);
        bindTexture(gl, kUnitLightVolume + i, GL_TEXTURE_3D,
                    v.present ? v.lightVolume[i] : t.dummy3d);
        const bool area = sh && f.lights[i].areaSamples > 0;
        bindTexture(gl, kUnitAreaShadow + i, GL_TEXTURE_2D_ARRAY,
                    area ? t.areaShadow[i] : t.dummyDepthArray);
        gl.BindSampler(kUnitAreaShadow + i, t.samplerCompare);
        bindTexture(gl, kUnitAreaTiles + i, GL_TEXTURE_2D, area ? t.areaTiles[i] : t.dummyDepth);
        gl.BindSampler(kUnitAreaTiles + i, t.samplerRaw);
    }
    bindTexture(gl, kUnitInScatter, GL_TEXTURE_3D, v.present ? v.inScatter : t.dummy3d);
    bindTexture(gl, kUnitHighlight, GL_TEXTURE_3D, v.present ? v.highlight : t.dummy3d);
}

void setLightingUniforms(ShaderProgram& p, const Frame& f) {
    const RenderSettings& rs = f.settings;
    const TransferFunction& tf = f.transfer;
    const GpuVolume& v = f.volume;
    p.use();
    p.set("uLightCount", int(f.lights.size()));
    int areaSamples = 0;
    for (std::size_t i = 0; i < f.lights.size(); ++i) {
        const GpuLight& l = f.lights[i];
        const std::string k = "[" + std::to_string(i) + "]";
        p.set("uLightType" + k, l.type);
        p.set("uLightPos" + k, l.position);
        p.set("uLightDir" + k, l.direction);
        p.set("uLightRadiance" + k, l.radiance);
        p.set("uLightProfile" + k, l.profile);
        p.set("uLightExponent" + k, l.exponent);
        p.set("uLightOuterAngle" + k, l.outerAngle);
        p.set("uLightInnerAngle" + k, l.innerAngle);
        p.set("uLightSourceRadius" + k, l.sourceRadius);
        p.set("uLightShadowed" + k, l.shadowed ? 1 : 0);
        p.set("uShadowClipFromWorld" + k, l.shadowClipFromWorld);
        p.set("uShadowOrigin" + k, l.shadowOrigin);
        p.set("uShadowFar" + k, l.shadowFar);
        p.set("uShadowTanHalfFov" + k, l.tanHalfFov);
        p.set("uShadowTexel" + k, 1.0f / float(rs.shadowMapSize));
        p.set("uShadowLightFromWorld" + k, l.shadowLightFromWorld);
        p.set("uAreaSamples" + k, l.areaSamples);
        p.set("uAreaTexel" + k, 1.0f / float(areaShadowMapSize(rs)));
        areaSamples = std::max(areaSamples, l.areaSamples);
    }
    if (areaSamples > 0) {
        const std::vector<Eigen::Vector2f> disc = areaLightDisc(areaSamples);
        f.gl.Uniform2fv(p.location("uAreaDisc"), areaSamples, disc[0].data());
    }
    p.set("uHasVolume", v.present ? 1 : 0);
    p.set("uDims", v.dims.cast<float>().eval());
    p.set("uOccBlock", float(rs.occupancyBlock));
    f.gl.Uniform3i(p.location("uOccDims"), v.occupancyDims.x(), v.occupancyDims.y(),
                   v.occupancyDims.z());
    p.set("uIndexFromWorld", f.indexFromWorld);
    p.set("uWorldFromIndex", Eigen::Matrix4f(v.worldFromIndex.matrix()));
    p.set("uAbsorption", tf.absorption);
    p.set("uScattering", tf.scattering);
    p.set("uCutoff", std::max(tf.densityCutoff, 1e-30f));
    p.set("uAnisotropy", tf.anisotropy);
    p.set("uForwardShare", tf.similarityTransport ? std::max(tf.anisotropy, 0.0f) : 0.0f);
    p.set("uPhaseScale", tf.vdbRenderPhase ? 4.0f * std::numbers::pi_v<float> : 1.0f);
}

}  // namespace vitreo::render::impl
