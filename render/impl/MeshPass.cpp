// Drawing the opaque meshes.
#include "render/impl/MeshPass.h"

#include <algorithm>

#include "render/impl/GlObjects.h"
#include "render/impl/LightingInputs.h"

namespace vitreo::render::impl {

namespace {

void drawMeshes(const Frame& f) {
    const GlFunctions& gl = f.gl;
    ShaderProgram& p = f.programs.mesh(f.gl, int(f.lights.size()), f.labels);
    setLightingUniforms(p, f);
    p.set("uClipFromWorld", f.clipFromWorld);
    p.set("uEye", f.camera.eye);
    p.set("uAmbient", Eigen::Vector3f(f.ambient.colour * f.ambient.intensity));
    p.set("uAmbientCoaxial", f.ambient.coaxial ? 1 : 0);
    p.set("uInterreflection", f.interreflection);
    for (const MeshDraw& d : f.meshes) {
        const SurfaceMaterial& m = d.material;
        p.set("uWorldFromObject", Eigen::Matrix4f(d.worldFromObject.matrix()));
        p.set("uNormalWorldFromObject",
              Eigen::Matrix3f(d.worldFromObject.linear().inverse().transpose()));
        p.set("uBaseColor", m.baseColor);
        p.set("uSpecular", m.specular);
        p.set("uShininess", std::max(m.shininess, 1.0f));
        const bool tex = d.texture != 0;
        p.set("uHasTexture", tex ? 1 : 0);
        p.set("uAboutPole", m.mapping == TextureMapping::AboutPole ? 1 : 0);
        const PoleFrame pole = poleFrame(m);
        p.set("uPoleAxis", pole.axis);
        p.set("uPoleRight", pole.right);
        p.set("uPoleUp", pole.up);
        p.set("uPoleMaxAngle", m.poleMaxAngleRad);
        bindTexture(gl, kUnitMaterial, GL_TEXTURE_2D, tex ? d.texture : f.targets.dummy2d);
        gl.BindVertexArray(d.mesh->vao);
        gl.DrawElements(GL_TRIANGLES, d.mesh->indexCount, GL_UNSIGNED_INT, nullptr);
    }
}

}  // namespace

void renderMeshes(const Frame& f) {
    const GlFunctions& gl = f.gl;
    const RenderSettings& rs = f.settings;
    gl.BindFramebuffer(GL_FRAMEBUFFER, f.targets.opaqueFbo);
    gl.Viewport(0, 0, rs.width, rs.height);
    gl.ClearColor(rs.background.x(), rs.background.y(), rs.background.z(), rs.background.w());
    gl.ClearDepth(1.0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (!f.meshes.empty()) drawMeshes(f);
    gl.Finish();
}

}  // namespace vitreo::render::impl
