// Dispatching the light-volume and in-scatter compute shaders.
#include "render/impl/LightVolumePass.h"

#include <algorithm>

#include "render/impl/LightingInputs.h"

namespace vitreo::render::impl {

void computeLightVolumes(const Frame& f, LightVolumeWork work, LightVolumeWork inScatterWork) {
    if (!f.volume.present || f.lights.empty()) return;
    const GlFunctions& gl = f.gl;
    const RenderSettings& rs = f.settings;
    const TransferFunction& tf = f.transfer;
    const Eigen::Vector3i ld = f.volume.lightVolumeDims;
    // 8 x 8 x 4 invocations per work group (local_size of both shaders): llvmpipe spends a
    // fixed time on each group, small against 256 invocations' work.
    const auto dispatch = [&] {
        gl.DispatchCompute((ld.x() + 7) / 8, (ld.y() + 7) / 8, (ld.z() + 3) / 4);
    };
    const bool partial = work == LightVolumeWork::Partial && !f.volume.changed.isEmpty();
    const bool march = work == LightVolumeWork::Full || partial;
    // A voxel's transmittance reads the density trilinearly along its ray: a changed voxel
    // reaches one voxel around it.
    const Eigen::Vector3f changedLo = f.volume.changed.min().cast<float>().array() - 1.0f;
    const Eigen::Vector3f changedHi = f.volume.changed.max().cast<float>().array() + 1.0f;
    for (std::size_t i = 0; march && i < f.lights.size(); ++i) {
        ShaderProgram& p = f.programs.lightVolume(gl, int(i));
        setLightingUniforms(p, f);
        p.set("uShadowStep", rs.shadowStepVoxels);
        p.set("uGain", tf.shadowGain);
        p.set("uPartial", partial ? 1 : 0);
        p.set("uChangedLo", changedLo);
        p.set("uChangedHi", changedHi);
        gl.BindImageTexture(0, f.volume.lightVolume[i], 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        dispatch();
    }
    gl.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    if (inScatterWork == LightVolumeWork::Reuse) {
        gl.Finish();
        return;
    }
    ShaderProgram& q = f.programs.inScatter(gl, int(f.lights.size()));
    setLightingUniforms(q, f);
    const bool partialInScatter = inScatterWork == LightVolumeWork::Partial && partial;
    q.set("uPartial", partialInScatter ? 1 : 0);
    q.set("uChangedLo", changedLo);
    q.set("uChangedHi", changedHi);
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
