// Dispatching the light-volume and in-scatter compute shaders.
#include "render/impl/LightVolumePass.h"

#include <algorithm>

#include "render/impl/LightingInputs.h"

namespace vitreo::render::impl {

void computeLightVolumes(const Frame& f, bool march) {
    if (!f.volume.present || f.lights.empty()) return;
    const GlFunctions& gl = f.gl;
    const RenderSettings& rs = f.settings;
    const TransferFunction& tf = f.transfer;
    const Eigen::Vector3i ld = f.volume.lightVolumeDims;
    // 4^3 invocations per work group (local_size of both shaders).
    const auto dispatch = [&] {
        gl.DispatchCompute((ld.x() + 3) / 4, (ld.y() + 3) / 4, (ld.z() + 3) / 4);
    };
    ShaderProgram& p = *f.programs.lightVolume;
    setLightingUniforms(p, f);
    p.set("uShadowStep", rs.shadowStepVoxels);
    p.set("uGain", tf.shadowGain);
    for (std::size_t i = 0; march && i < f.lights.size(); ++i) {
        p.set("uLight", int(i));
        gl.BindImageTexture(0, f.volume.lightVolume[i], 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        dispatch();
    }
    gl.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    ShaderProgram& q = *f.programs.inScatter;
    setLightingUniforms(q, f);
    q.set("uEye", f.camera.eye);
    q.set("uSpecular", tf.specular);
    q.set("uShininess", std::max(tf.shininess, 1.0f));
    q.set("uGradientFull", tf.gradientForFullSurface);
    gl.BindImageTexture(0, f.volume.inScatter, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    gl.BindImageTexture(1, f.volume.highlight, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    dispatch();
    gl.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    gl.Finish();
}

}  // namespace vitreo::render::impl
