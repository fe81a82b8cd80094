// Drawing the full-screen triangle of the gel march.
#include "render/impl/VolumePass.h"

#include <cmath>
#include <numbers>

#include "render/impl/GlObjects.h"
#include "render/impl/LightingInputs.h"

namespace vitreo::render::impl {

void marchVolume(const Frame& f) {
    const GlFunctions& gl = f.gl;
    const RenderSettings& rs = f.settings;
    const Camera& camera = f.camera;
    gl.Disable(GL_DEPTH_TEST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, f.targets.volumeFbo);
    gl.Viewport(0, 0, rs.width, rs.height);
    bindTexture(gl, kUnitOpaqueColor, GL_TEXTURE_2D, f.targets.opaqueColor);
    bindTexture(gl, kUnitOpaqueDepth, GL_TEXTURE_2D, f.targets.opaqueDepth);
    // The highlights are a separate program: llvmpipe runs both sides of a branch. With one
    // lamp they come in the in-scatter's alpha (shaders/inscatter.comp writes them so).
    const bool highlights = f.transfer.specular > 0.0f && !f.lights.empty();
    ShaderProgram& p = f.programs.volume(gl, !highlights            ? GelHighlights::None
                                             : f.lights.size() == 1 ? GelHighlights::InScatterAlpha
                                                                    : GelHighlights::OwnTexture);
    setLightingUniforms(p, f);
    p.set("uWorldFromClip", f.worldFromClip);
    // Rays from the camera's axes rather than by unprojecting the far plane (shaders/volume.frag).
    const float tanY = std::tan(0.5f * camera.verticalFovDeg * std::numbers::pi_v<float> / 180.0f);
    const Eigen::Matrix3f worldRayFromNdc =
        camera.worldFromCamera().linear() *
        Eigen::Vector3f(tanY * f.aspect, tanY, 1.0f).asDiagonal();
    p.set("uWorldRayFromNdc", worldRayFromNdc);
    p.set("uEye", camera.eye);
    p.set("uViewport", Eigen::Vector2f(float(rs.width), float(rs.height)));
    p.set("uStep", rs.stepVoxels);
    p.set("uMinT", rs.minTransmittance);
    p.set("uAmbient", Eigen::Vector3f(f.ambient.colour * f.ambient.intensity));
    p.set("uAmbientCoaxial", f.ambient.coaxial ? 1 : 0);
    p.set("uInterreflection", f.interreflection);
    gl.BindVertexArray(f.targets.emptyVao);
    gl.DrawArrays(GL_TRIANGLES, 0, 3);
    gl.Finish();
}

}  // namespace vitreo::render::impl
