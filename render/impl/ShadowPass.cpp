// Shadow frusta fitted to the scene's bounds, and the depth maps rendered through them.
#include "render/impl/ShadowPass.h"

#include <algorithm>
#include <cmath>

namespace vitreo::render::impl {

namespace {

using Corner = Eigen::AlignedBox3f::CornerType;

// World -> light view (OpenGL's look-at: the light looks along its -z).
Eigen::Matrix4f lookAtMatrix(const Eigen::Vector3f& eye, const Eigen::Vector3f& forward) {
    const Eigen::Vector3f z = -forward.normalized();
    const Eigen::Vector3f helper =
        std::abs(z.y()) < 0.9f ? Eigen::Vector3f::UnitY() : Eigen::Vector3f::UnitX();
    const Eigen::Vector3f x = helper.cross(z).normalized();
    const Eigen::Vector3f y = z.cross(x);
    Eigen::Matrix4f lightFromWorld = Eigen::Matrix4f::Identity();
    lightFromWorld.block<1, 3>(0, 0) = x.transpose();
    lightFromWorld.block<1, 3>(1, 0) = y.transpose();
    lightFromWorld.block<1, 3>(2, 0) = z.transpose();
    lightFromWorld(0, 3) = -x.dot(eye);
    lightFromWorld(1, 3) = -y.dot(eye);
    lightFromWorld(2, 3) = -z.dot(eye);
    return lightFromWorld;
}

// The world box around `box` placed by `worldFrom`.
Eigen::AlignedBox3f worldBox(const Eigen::AlignedBox3f& box, const Eigen::Affine3f& worldFrom) {
    Eigen::AlignedBox3f world;
    for (int c = 0; c < 8; ++c) world.extend(worldFrom * box.corner(static_cast<Corner>(c)));
    return world;
}

// World bounds of the meshes and the gel (the origin alone when there is neither).
Eigen::AlignedBox3f sceneBounds(const Frame& f, bool& anyCaster) {
    Eigen::AlignedBox3f bounds;
    anyCaster = false;
    for (const MeshDraw& m : f.meshes) {
        if (m.mesh->bounds.isEmpty()) continue;
        bounds.extend(worldBox(m.mesh->bounds, m.worldFromObject));
        anyCaster = anyCaster || m.material.castsShadow;
    }
    if (f.volume.present) {
        const Eigen::AlignedBox3f box(
            Eigen::Vector3f::Constant(-0.5f),
            f.volume.dims.cast<float>() - Eigen::Vector3f::Constant(0.5f));
        bounds.extend(worldBox(box, f.volume.worldFromIndex));
    }
    if (bounds.isEmpty()) bounds.extend(Eigen::Vector3f::Zero());
    return bounds;
}

// A spot: a perspective frustum from the lamp reaching the farthest corner of the bounds. A
// directional light: an orthographic box around the bounds' bounding sphere.
void fitShadowFrustum(GpuLight& l, const Eigen::AlignedBox3f& bounds) {
    Eigen::Matrix4f lightFromWorld, clipFromLight = Eigen::Matrix4f::Zero();
    if (l.type == 0) {
        float farMm = 0.0f;
        for (int c = 0; c < 8; ++c)
            farMm = std::max(farMm, (bounds.corner(static_cast<Corner>(c)) - l.position).norm());
        farMm = farMm * 1.01f + 1.0f;
        const float nearMm = std::max(1e-3f, farMm * 1e-5f);
        lightFromWorld = lookAtMatrix(l.position, l.direction);
        const float f = 1.0f / l.tanHalfFov;
        clipFromLight(0, 0) = f;
        clipFromLight(1, 1) = f;
        clipFromLight(2, 2) = (farMm + nearMm) / (nearMm - farMm);
        clipFromLight(2, 3) = 2.0f * farMm * nearMm / (nearMm - farMm);
        clipFromLight(3, 2) = -1.0f;
        l.shadowFar = farMm;
    } else {
        const Eigen::Vector3f c = bounds.center();
        const float r = std::max(0.5f * bounds.diagonal().norm(), 1e-3f) * 1.01f;
        const Eigen::Vector3f eye = c + l.direction * r;
        lightFromWorld = lookAtMatrix(eye, -l.direction);
        clipFromLight(0, 0) = 1.0f / r;
        clipFromLight(1, 1) = 1.0f / r;
        clipFromLight(2, 2) = -1.0f / r;  // z_light in [-2r, 0] -> [-1, 1]
        clipFromLight(2, 3) = -1.0f;
        clipFromLight(3, 3) = 1.0f;
        l.shadowOrigin = eye;
        l.shadowFar = 2.0f * r;
        l.tanHalfFov = r;
    }
    l.shadowClipFromWorld = clipFromLight * lightFromWorld;
}

void drawShadowMap(const Frame& f, const GpuLight& l, GLuint fbo) {
    const GlFunctions& gl = f.gl;
    gl.BindFramebuffer(GL_FRAMEBUFFER, fbo);
    gl.Viewport(0, 0, f.settings.shadowMapSize, f.settings.shadowMapSize);
    gl.ClearDepth(1.0);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    ShaderProgram& p = *f.programs.shadow;
    p.use();
    p.set("uClipFromWorld", l.shadowClipFromWorld);
    p.set("uType", l.type);
    p.set("uLightPos", l.position);
    p.set("uDirToLight", l.direction);
    p.set("uOrigin", l.shadowOrigin);
    p.set("uFar", l.shadowFar);
    for (const MeshDraw& m : f.meshes) {
        if (!m.material.castsShadow) continue;
        p.set("uWorldFromObject", Eigen::Matrix4f(m.worldFromObject.matrix()));
        gl.BindVertexArray(m.mesh->vao);
        gl.DrawElements(GL_TRIANGLES, m.mesh->indexCount, GL_UNSIGNED_INT, nullptr);
    }
}

// Distance from `p` to the nearest bounds of a shadow-casting mesh (infinite without one).
float nearestCasterMm(const Frame& f, const Eigen::Vector3f& p) {
    float nearest = INFINITY;
    for (const MeshDraw& m : f.meshes) {
        if (!m.material.castsShadow || m.mesh->bounds.isEmpty()) continue;
        const Eigen::AlignedBox3f world = worldBox(m.mesh->bounds, m.worldFromObject);
        nearest = std::min(nearest, std::sqrt(world.squaredExteriorDistance(p)));
    }
    return nearest;
}

}  // namespace

void renderShadowMaps(Frame& f, bool draw) {
    bool anyCaster = false;
    const Eigen::AlignedBox3f bounds = sceneBounds(f, anyCaster);
    const GlFunctions& gl = f.gl;
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    for (std::size_t i = 0; i < f.lights.size(); ++i) {
        GpuLight& l = f.lights[i];
        fitShadowFrustum(l, bounds);
        l.nearestCaster = nearestCasterMm(f, l.position);
        l.shadowed = l.wantsShadow && anyCaster;
        if (l.shadowed && draw) drawShadowMap(f, l, f.targets.shadowFbo[i]);
    }
    gl.Finish();
}

}  // namespace vitreo::render::impl
