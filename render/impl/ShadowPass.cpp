// Shadow frusta fitted to the scene's bounds, and the depth maps rendered through them.
#include "render/impl/ShadowPass.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "render/impl/GlObjects.h"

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
    l.shadowLightFromWorld = lightFromWorld;
    l.shadowClipFromLight = clipFromLight;
    l.shadowClipFromWorld = clipFromLight * lightFromWorld;
}

// The casters' depth from `lampMm` through `clipFromWorld` into the bound framebuffer, `size`
// texels square.
void drawShadowMap(const Frame& f, const GpuLight& l, const Eigen::Matrix4f& clipFromWorld,
                   const Eigen::Vector3f& lampMm, int size) {
    const GlFunctions& gl = f.gl;
    gl.Viewport(0, 0, size, size);
    gl.ClearDepth(1.0);
    gl.Clear(GL_DEPTH_BUFFER_BIT);
    ShaderProgram& p = *f.programs.shadow;
    p.use();
    p.set("uClipFromWorld", clipFromWorld);
    p.set("uType", l.type);
    p.set("uLightPos", lampMm);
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

// One map per point of the spot's disc, each seen from that point with the centre's
// orientation and projection: the point's offset is a shift in the light's own x and y.
void drawAreaShadowMaps(const Frame& f, const GpuLight& l, int slot) {
    const GlFunctions& gl = f.gl;
    const std::vector<Eigen::Vector2f> disc = areaLightDisc(l.areaSamples);
    const Eigen::Matrix3f worldFromLight = l.shadowLightFromWorld.block<3, 3>(0, 0).transpose();
    gl.BindFramebuffer(GL_FRAMEBUFFER, f.targets.areaShadowFbo);
    gl.DrawBuffers(0, nullptr);
    for (int s = 0; s < l.areaSamples; ++s) {
        const Eigen::Vector3f offset(l.sourceRadius * disc[s].x(), l.sourceRadius * disc[s].y(),
                                     0.0f);
        Eigen::Matrix4f pointFromLight = Eigen::Matrix4f::Identity();
        pointFromLight.block<3, 1>(0, 3) = -offset;
        gl.FramebufferTextureLayer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, f.targets.areaShadow[slot],
                                   0, s);
        drawShadowMap(f, l, l.shadowClipFromLight * pointFromLight * l.shadowLightFromWorld,
                      l.position + worldFromLight * offset, areaShadowMapSize(f.settings));
    }
}

// The tiles of where the soft shadow can fall. A caster at depth dB (along the light's axis)
// hides part of the disc from p (at depth dQ) only where, seen from the disc's centre, it lies
// within R (dQ - dB) / (dB dQ) < R / dB of p's direction (similar triangles, in tan units; k =
// 1 / (2 tan(half fov)) times that in the map's uv). So each tile's nearest caster (from
// shaders/shadowtiles.comp; its axial depth at least its distance times the cosine at the
// tile's outer corner) is spread over the tiles within that reach, plus one for the bilinear
// lookups' neighbours; a tile left at 1 sees no caster.
void reduceShadowTiles(const Frame& f, const GpuLight& l, int slot) {
    const GlFunctions& gl = f.gl;
    const FrameTargets& t = f.targets;
    const int size = f.settings.shadowMapSize;
    const int n = (size + kShadowTile - 1) / kShadowTile;
    ShaderProgram& p = *f.programs.shadowTiles;
    p.use();
    bindTexture(gl, kUnitShadowDepth + slot, GL_TEXTURE_2D, t.shadowDepth[slot]);
    gl.BindSampler(kUnitShadowDepth + slot, t.samplerRaw);
    p.set("uDepth", kUnitShadowDepth + slot);
    gl.BindImageTexture(0, t.areaTiles[slot], 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_R32F);
    gl.DispatchCompute((n + 7) / 8, (n + 7) / 8, 1);
    gl.MemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    std::vector<float> nearest(std::size_t(n) * n), spread(nearest.size(), 1.0f);
    gl.GetTextureImage(t.areaTiles[slot], 0, GL_RED, GL_FLOAT, GLsizei(nearest.size() * 4),
                       nearest.data());
    const float k = 0.5f / l.tanHalfFov, tilesPerUv = float(size) / float(kShadowTile);
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const float z = nearest[std::size_t(y) * n + x];
            if (z >= 1.0f) continue;
            // tan of the tile's outer corner from the axis, along x and y.
            const float tx = std::max(std::abs(float(x) / tilesPerUv - 0.5f),
                                      std::abs(float(x + 1) / tilesPerUv - 0.5f)) /
                             k;
            const float ty = std::max(std::abs(float(y) / tilesPerUv - 0.5f),
                                      std::abs(float(y + 1) / tilesPerUv - 0.5f)) /
                             k;
            const float axialMm = z * l.shadowFar / std::sqrt(1.0f + tx * tx + ty * ty);
            const float reachTiles =
                axialMm > 1e-6f ? k * l.sourceRadius / axialMm * tilesPerUv + 1.0f : float(n);
            const int r = int(std::min(std::ceil(reachTiles), float(n)));
            for (int v = std::max(0, y - r); v <= std::min(n - 1, y + r); ++v)
                for (int u = std::max(0, x - r); u <= std::min(n - 1, x + r); ++u) {
                    float& out = spread[std::size_t(v) * n + u];
                    out = std::min(out, z);
                }
        }
    gl.BindTexture(GL_TEXTURE_2D, t.areaTiles[slot]);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R32F, n, n, 0, GL_RED, GL_FLOAT, spread.data());
}

}  // namespace

bool wantsAreaShadow(const GpuLight& l, const RenderSettings& settings) {
    return l.type == 0 && l.wantsShadow && l.sourceRadius > 0.0f && settings.areaLightSamples > 0;
}

std::vector<Eigen::Vector2f> areaLightDisc(int n) {
    // Vogel's spiral: point k at radius sqrt((k + 1/2) / n), turned by the golden angle from the
    // last, so that every ring of the disc holds its share of the points.
    std::vector<Eigen::Vector2f> disc;
    for (int k = 0; k < n; ++k) {
        const double r = std::sqrt((k + 0.5) / n), a = k * 2.399963229728653;
        disc.emplace_back(float(r * std::cos(a)), float(r * std::sin(a)));
    }
    return disc;
}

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
        l.shadowed = l.wantsShadow && anyCaster;
        l.areaSamples = l.shadowed && wantsAreaShadow(l, f.settings) && f.targets.areaShadow[i] != 0
                            ? f.settings.areaLightSamples
                            : 0;
        if (!l.shadowed || !draw) continue;
        gl.BindFramebuffer(GL_FRAMEBUFFER, f.targets.shadowFbo[i]);
        drawShadowMap(f, l, l.shadowClipFromWorld, l.position, f.settings.shadowMapSize);
        if (l.areaSamples == 0) continue;
        drawAreaShadowMaps(f, l, int(i));
        reduceShadowTiles(f, l, int(i));
    }
    gl.Finish();
}

}  // namespace vitreo::render::impl
