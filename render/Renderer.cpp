// The renderer's passes: shadow maps, light volumes (compute), opaque meshes, the gel
// ray-march over them, sRGB encoding and read-back.
#include "render/Renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "render/Error.h"
#include "render/impl/GlFunctions.h"
#include "render/impl/ShaderProgram.h"

namespace vitreo::render {

namespace {

using impl::GlFunctions;
using impl::ShaderProgram;
using Clock = std::chrono::steady_clock;

constexpr int kMaxLights = Lights::kMaxSpotLights + Lights::kMaxDirectionalLights;
// Texture units, fixed per role (each sampler uniform has its own unit). The gel march's
// samplers come first: llvmpipe generates much slower code for high sampler units.
constexpr int kUnitDensity = 0, kUnitOccupancy = 1, kUnitInScatter = 2, kUnitHighlight = 3,
              kUnitOpaqueColor = 4, kUnitOpaqueDepth = 5, kUnitLightVolume = 6,
              kUnitShadowDepth = kUnitLightVolume + kMaxLights,
              kUnitShadowCompare = kUnitShadowDepth + kMaxLights,
              kUnitMaterial = kUnitShadowCompare + kMaxLights, kUnitLinear = kUnitMaterial + 1;

double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

// A mesh's GL objects. Outside the anonymous namespace because Renderer::State holds them
// (GCC's -Wsubobject-linkage, in the unity build that includes this file).
namespace impl {
struct GpuMesh {
    GLuint vao = 0, buffers[4] = {0, 0, 0, 0};
    GLsizei indexCount = 0;
    Eigen::AlignedBox3f bounds;
};
}  // namespace impl

namespace {

using impl::GpuMesh;

// Per light, what the shaders need (see shaders/lights.glsl).
struct LightGpu {
    int type = 0;  // 0 spot, 1 directional
    Eigen::Vector3f position = Eigen::Vector3f::Zero(), direction = Eigen::Vector3f::UnitZ();
    Eigen::Vector3f radiance = Eigen::Vector3f::Zero();
    float cosOuter = 0, cosInner = 1, sourceRadius = 0;
    bool wantsShadow = false, shadowed = false;
    Eigen::Matrix4f shadowClipFromWorld = Eigen::Matrix4f::Identity();
    Eigen::Vector3f shadowOrigin = Eigen::Vector3f::Zero();
    float shadowFar = 1, tanHalfFov = 1;
};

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

void checkFinite(bool ok, const std::string& what) {
    if (!ok) throw RenderError("lights: " + what + " must be finite (got NaN or infinity)");
}

}  // namespace

struct Renderer::State {
    GlContext& context;
    const GlFunctions& gl;
    RenderSettings settings;
    TransferFunction transfer;
    FrameStats stats;

    std::unique_ptr<ShaderProgram> meshProgram, shadowProgram, volumeProgram,
        volumeHighlightProgram, encodeProgram, lightVolumeProgram, inScatterProgram;
    GLuint emptyVao = 0;
    GLuint opaqueFbo = 0, opaqueColor = 0, opaqueDepth = 0;
    GLuint volumeFbo = 0, volumeColor = 0, volumeSamples = 0;
    GLuint encodeFbo = 0, encodeColor = 0;
    GLuint shadowFbo[kMaxLights] = {}, shadowDepth[kMaxLights] = {};
    GLuint lightVolume[kMaxLights] = {};
    GLuint inScatter = 0;  // the lamps' light scattered towards the eye, per light voxel
    GLuint highlight = 0;  // the lamps' light reflected off gel surfaces towards the eye
    Eigen::Vector3i lightVolumeDims = Eigen::Vector3i::Zero();
    GLuint samplerRaw = 0, samplerCompare = 0;
    GLuint dummy3d = 0, dummyDepth = 0, dummy2d = 0;

    bool hasVolume = false;
    GLuint density = 0, occupancy = 0;
    Eigen::Vector3i dims = Eigen::Vector3i::Zero(), occupancyDims = Eigen::Vector3i::Ones();
    Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();

    std::map<const Mesh*, GpuMesh> gpuMeshes;
    std::map<std::string, GLuint> textures;
    std::vector<MeshInstance> instances;

    State(GlContext& c, RenderSettings s) : context(c), gl(c.gl()), settings(std::move(s)) {}

    GLuint makeTexture2D(GLenum internal, int w, int h, GLenum format, GLenum type, GLenum filter) {
        GLuint t = 0;
        gl.GenTextures(1, &t);
        gl.BindTexture(GL_TEXTURE_2D, t);
        gl.TexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, nullptr);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        return t;
    }

    GLuint makeTexture3D(GLenum internal, const Eigen::Vector3i& d, GLenum format, GLenum type,
                         const void* data, GLenum filter) {
        GLuint t = 0;
        gl.GenTextures(1, &t);
        gl.BindTexture(GL_TEXTURE_3D, t);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        gl.TexImage3D(GL_TEXTURE_3D, 0, internal, d.x(), d.y(), d.z(), 0, format, type, data);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MIN_FILTER, filter);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_MAG_FILTER, filter);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
        gl.TexParameteri(GL_TEXTURE_3D, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
        return t;
    }

    GLuint makeFbo(std::initializer_list<std::pair<GLenum, GLuint>> attachments) {
        GLuint f = 0;
        gl.GenFramebuffers(1, &f);
        gl.BindFramebuffer(GL_FRAMEBUFFER, f);
        std::vector<GLenum> draw;
        for (auto [point, tex] : attachments) {
            gl.FramebufferTexture2D(GL_FRAMEBUFFER, point, GL_TEXTURE_2D, tex, 0);
            if (point != GL_DEPTH_ATTACHMENT) draw.push_back(point);
        }
        if (draw.empty())
            gl.DrawBuffers(0, nullptr);
        else
            gl.DrawBuffers(static_cast<GLsizei>(draw.size()), draw.data());
        const GLenum status = gl.CheckFramebufferStatus(GL_FRAMEBUFFER);
        if (status != GL_FRAMEBUFFER_COMPLETE) {
            std::ostringstream msg;
            msg << "framebuffer incomplete (status 0x" << std::hex << status << ")";
            throw GlError(msg.str());
        }
        return f;
    }

    void bindSamplerUnits(ShaderProgram& p) {
        p.use();
        p.set("uDensity", kUnitDensity);
        p.set("uOccupancy", kUnitOccupancy);
        p.set("uOpaqueColor", kUnitOpaqueColor);
        p.set("uOpaqueDepth", kUnitOpaqueDepth);
        p.set("uTexture", kUnitMaterial);
        p.set("uLinear", kUnitLinear);
        p.set("uInScatter", kUnitInScatter);
        p.set("uHighlight", kUnitHighlight);
        for (int i = 0; i < kMaxLights; ++i) {
            const std::string k = "[" + std::to_string(i) + "]";
            p.set("uShadowDepth" + k, kUnitShadowDepth + i);
            p.set("uShadowCompare" + k, kUnitShadowCompare + i);
            p.set("uLightVolume" + k, kUnitLightVolume + i);
        }
    }

    void checkGl(const char* where) {
        const GLenum e = gl.GetError();
        if (e != GL_NO_ERROR) {
            std::ostringstream msg;
            msg << "GL error 0x" << std::hex << e << " in " << where;
            throw GlError(msg.str());
        }
    }
};

Renderer::Renderer(GlContext& context, RenderSettings settings)
    : mState(std::make_unique<State>(context, std::move(settings))) {
    State& s = *mState;
    const RenderSettings& rs = s.settings;
    if (rs.width <= 0 || rs.height <= 0 || rs.width > 16384 || rs.height > 16384) {
        std::ostringstream msg;
        msg << "image size must be between 1x1 and 16384x16384, got " << rs.width << "x"
            << rs.height;
        throw RenderError(msg.str());
    }
    if (!(rs.stepVoxels > 0.0f) || !(rs.shadowStepVoxels > 0.0f) || !std::isfinite(rs.stepVoxels) ||
        !std::isfinite(rs.shadowStepVoxels))
        throw RenderError("step sizes must be positive and finite");
    if (rs.shadowMapSize < 16 || rs.shadowMapSize > 8192)
        throw RenderError("shadow map size must be in [16, 8192]");
    if (rs.lightVolumeMaxDim < 4 || rs.occupancyBlock < 1)
        throw RenderError("light volume resolution must be >= 4 and occupancy block >= 1");
    context.makeCurrent();
    const GlFunctions& gl = s.gl;
    const std::string defines = "#define MAX_LIGHTS " + std::to_string(kMaxLights) + "\n";
    s.meshProgram = std::make_unique<ShaderProgram>(
        gl,
        std::vector<std::pair<GLenum, std::string>>{{GL_VERTEX_SHADER, "mesh.vert"},
                                                    {GL_FRAGMENT_SHADER, "mesh.frag"}},
        defines);
    s.shadowProgram = std::make_unique<ShaderProgram>(
        gl,
        std::vector<std::pair<GLenum, std::string>>{{GL_VERTEX_SHADER, "shadow.vert"},
                                                    {GL_FRAGMENT_SHADER, "shadow.frag"}},
        defines);
    const std::vector<std::pair<GLenum, std::string>> volumeStages{
        {GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "volume.frag"}};
    s.volumeProgram =
        std::make_unique<ShaderProgram>(gl, volumeStages, defines + "#define GEL_HIGHLIGHTS 0\n");
    s.volumeHighlightProgram =
        std::make_unique<ShaderProgram>(gl, volumeStages, defines + "#define GEL_HIGHLIGHTS 1\n");
    s.encodeProgram = std::make_unique<ShaderProgram>(
        gl,
        std::vector<std::pair<GLenum, std::string>>{{GL_VERTEX_SHADER, "fullscreen.vert"},
                                                    {GL_FRAGMENT_SHADER, "encode.frag"}},
        defines);
    s.lightVolumeProgram = std::make_unique<ShaderProgram>(
        gl, std::vector<std::pair<GLenum, std::string>>{{GL_COMPUTE_SHADER, "lightvolume.comp"}},
        defines);
    s.inScatterProgram = std::make_unique<ShaderProgram>(
        gl, std::vector<std::pair<GLenum, std::string>>{{GL_COMPUTE_SHADER, "inscatter.comp"}},
        defines);
    for (ShaderProgram* p :
         {s.meshProgram.get(), s.volumeProgram.get(), s.volumeHighlightProgram.get(),
          s.encodeProgram.get(), s.lightVolumeProgram.get(), s.inScatterProgram.get()})
        s.bindSamplerUnits(*p);

    gl.GenVertexArrays(1, &s.emptyVao);
    const int w = rs.width, h = rs.height;
    s.opaqueColor = s.makeTexture2D(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, GL_NEAREST);
    s.opaqueDepth =
        s.makeTexture2D(GL_DEPTH_COMPONENT32F, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
    s.opaqueFbo =
        s.makeFbo({{GL_COLOR_ATTACHMENT0, s.opaqueColor}, {GL_DEPTH_ATTACHMENT, s.opaqueDepth}});
    s.volumeColor = s.makeTexture2D(GL_RGBA32F, w, h, GL_RGBA, GL_FLOAT, GL_NEAREST);
    s.volumeSamples = s.makeTexture2D(GL_R32F, w, h, GL_RED, GL_FLOAT, GL_NEAREST);
    s.volumeFbo =
        s.makeFbo({{GL_COLOR_ATTACHMENT0, s.volumeColor}, {GL_COLOR_ATTACHMENT1, s.volumeSamples}});
    s.encodeColor = s.makeTexture2D(GL_RGBA8, w, h, GL_RGBA, GL_UNSIGNED_BYTE, GL_NEAREST);
    s.encodeFbo = s.makeFbo({{GL_COLOR_ATTACHMENT0, s.encodeColor}});
    for (int i = 0; i < kMaxLights; ++i) {
        s.shadowDepth[i] =
            s.makeTexture2D(GL_DEPTH_COMPONENT32F, rs.shadowMapSize, rs.shadowMapSize,
                            GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
        s.shadowFbo[i] = s.makeFbo({{GL_DEPTH_ATTACHMENT, s.shadowDepth[i]}});
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);

    gl.GenSamplers(1, &s.samplerRaw);
    gl.SamplerParameteri(s.samplerRaw, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    gl.SamplerParameteri(s.samplerRaw, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    gl.SamplerParameteri(s.samplerRaw, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.SamplerParameteri(s.samplerRaw, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.GenSamplers(1, &s.samplerCompare);
    gl.SamplerParameteri(s.samplerCompare, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.SamplerParameteri(s.samplerCompare, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.SamplerParameteri(s.samplerCompare, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.SamplerParameteri(s.samplerCompare, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.SamplerParameteri(s.samplerCompare, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    gl.SamplerParameteri(s.samplerCompare, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);

    // Placeholders so every sampler always reads a complete texture of its type.
    const float zero = 0.0f, ones[4] = {1, 1, 1, 1}, farDepth = 1.0f;
    s.dummy3d = s.makeTexture3D(GL_RGBA16F, {1, 1, 1}, GL_RGBA, GL_FLOAT, ones, GL_NEAREST);
    (void)zero;
    s.dummyDepth =
        s.makeTexture2D(GL_DEPTH_COMPONENT32F, 1, 1, GL_DEPTH_COMPONENT, GL_FLOAT, GL_NEAREST);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT32F, 1, 1, 0, GL_DEPTH_COMPONENT, GL_FLOAT,
                  &farDepth);
    s.dummy2d = s.makeTexture2D(GL_RGBA8, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, GL_NEAREST);
    const unsigned char white[4] = {255, 255, 255, 255};
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    s.checkGl("renderer set-up");
}

Renderer::~Renderer() {
    State& s = *mState;
    try {
        s.context.makeCurrent();
    } catch (...) {
        return;  // the context is gone; GL objects went with it
    }
    const GlFunctions& gl = s.gl;
    for (auto& [mesh, g] : s.gpuMeshes) {
        gl.DeleteVertexArrays(1, &g.vao);
        gl.DeleteBuffers(4, g.buffers);
    }
    for (auto& [path, t] : s.textures) gl.DeleteTextures(1, &t);
    GLuint tex[] = {s.opaqueColor, s.opaqueDepth, s.volumeColor, s.volumeSamples, s.encodeColor,
                    s.dummy3d,     s.dummyDepth,  s.dummy2d,     s.density,       s.occupancy};
    gl.DeleteTextures(sizeof tex / sizeof tex[0], tex);
    gl.DeleteTextures(kMaxLights, s.shadowDepth);
    gl.DeleteTextures(kMaxLights, s.lightVolume);
    gl.DeleteTextures(1, &s.inScatter);
    gl.DeleteTextures(1, &s.highlight);
    GLuint fbo[] = {s.opaqueFbo, s.volumeFbo, s.encodeFbo};
    gl.DeleteFramebuffers(3, fbo);
    gl.DeleteFramebuffers(kMaxLights, s.shadowFbo);
    GLuint samplers[] = {s.samplerRaw, s.samplerCompare};
    gl.DeleteSamplers(2, samplers);
    gl.DeleteVertexArrays(1, &s.emptyVao);
    s.meshProgram.reset();
    s.shadowProgram.reset();
    s.volumeProgram.reset();
    s.volumeHighlightProgram.reset();
    s.encodeProgram.reset();
    s.lightVolumeProgram.reset();
    s.inScatterProgram.reset();
}

const RenderSettings& Renderer::settings() const {
    return mState->settings;
}
const FrameStats& Renderer::lastFrameStats() const {
    return mState->stats;
}

void Renderer::setTransferFunction(const TransferFunction& transfer) {
    if (!transfer.absorption.allFinite() || !transfer.scattering.allFinite() ||
        transfer.absorption.minCoeff() < 0.0f || transfer.scattering.minCoeff() < 0.0f)
        throw RenderError("transfer function: absorption and scattering must be finite and >= 0");
    if (!(std::abs(transfer.anisotropy) <= 0.95f))
        throw RenderError("transfer function: anisotropy must be in [-0.95, 0.95]");
    if (!std::isfinite(transfer.densityCutoff) || !std::isfinite(transfer.specular) ||
        !std::isfinite(transfer.shininess) || !(transfer.gradientForFullSurface > 0.0f) ||
        !std::isfinite(transfer.shadowGain) || transfer.shadowGain < 0.0f)
        throw RenderError(
            "transfer function: cutoff, specular, shininess, gradient and gain "
            "must be finite (gradient > 0, gain >= 0)");
    mState->transfer = transfer;
}

void Renderer::setVolume(const VolumeData* volume) {
    State& s = *mState;
    s.context.makeCurrent();
    const GlFunctions& gl = s.gl;
    if (!volume || volume->empty()) {
        s.hasVolume = false;
        return;
    }
    if (volume->density.size() != volume->voxelCount())
        throw RenderError("volume: density holds " + std::to_string(volume->density.size()) +
                          " values for " + std::to_string(volume->voxelCount()) + " voxels");
    if (!volume->worldFromIndex.matrix().allFinite() ||
        std::abs(volume->worldFromIndex.linear().determinant()) < 1e-20f)
        throw RenderError("volume: worldFromIndex must be finite and invertible");
    GLint max3d = 0;
    gl.GetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max3d);
    if (volume->dims.maxCoeff() > max3d)
        throw RenderError("volume: " + std::to_string(volume->dims.maxCoeff()) +
                          " voxels along an axis exceed the GL limit of " + std::to_string(max3d));
    const Eigen::Vector3i d = volume->dims;
    if (s.hasVolume && s.dims == d && s.density) {
        gl.BindTexture(GL_TEXTURE_3D, s.density);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        gl.TexSubImage3D(GL_TEXTURE_3D, 0, 0, 0, 0, d.x(), d.y(), d.z(), GL_RED, GL_FLOAT,
                         volume->density.data());
    } else {
        if (s.density) gl.DeleteTextures(1, &s.density);
        s.density =
            s.makeTexture3D(GL_R16F, d, GL_RED, GL_FLOAT, volume->density.data(), GL_LINEAR);
    }
    // Occupancy: max density over each block plus a one-voxel apron (what trilinear
    // filtering inside the block can reach), so skipping is exact.
    const int b = s.settings.occupancyBlock;
    const Eigen::Vector3i od = (d.array() + b - 1) / b;
    std::vector<float> occ(std::size_t(od.prod()), 0.0f);
    for (int bz = 0; bz < od.z(); ++bz)
        for (int by = 0; by < od.y(); ++by)
            for (int bx = 0; bx < od.x(); ++bx) {
                float m = 0.0f;
                const int z1 = std::min((bz + 1) * b, d.z() - 1),
                          y1 = std::min((by + 1) * b, d.y() - 1),
                          x1 = std::min((bx + 1) * b, d.x() - 1);
                for (int z = std::max(bz * b - 1, 0); z <= z1; ++z)
                    for (int y = std::max(by * b - 1, 0); y <= y1; ++y) {
                        const float* row =
                            &volume->density[std::size_t(d.x()) * (y + std::size_t(d.y()) * z)];
                        for (int x = std::max(bx * b - 1, 0); x <= x1; ++x) m = std::max(m, row[x]);
                    }
                occ[bx + std::size_t(od.x()) * (by + std::size_t(od.y()) * bz)] = m;
            }
    if (s.occupancy) gl.DeleteTextures(1, &s.occupancy);
    s.occupancy = s.makeTexture3D(GL_R32F, od, GL_RED, GL_FLOAT, occ.data(), GL_NEAREST);
    // Light volumes: dims divided by the smallest integer that fits lightVolumeMaxDim.
    const int factor = std::max(
        1, (d.maxCoeff() + s.settings.lightVolumeMaxDim - 1) / s.settings.lightVolumeMaxDim);
    const Eigen::Vector3i ld = (d.array() + factor - 1) / factor;
    if (ld != s.lightVolumeDims || !s.lightVolume[0]) {
        gl.DeleteTextures(kMaxLights, s.lightVolume);
        gl.DeleteTextures(1, &s.inScatter);
        gl.DeleteTextures(1, &s.highlight);
        s.inScatter = s.makeTexture3D(GL_RGBA32F, ld, GL_RGBA, GL_FLOAT, nullptr, GL_LINEAR);
        s.highlight = s.makeTexture3D(GL_RGBA32F, ld, GL_RGBA, GL_FLOAT, nullptr, GL_LINEAR);
        for (int i = 0; i < kMaxLights; ++i)
            s.lightVolume[i] =
                s.makeTexture3D(GL_RGBA32F, ld, GL_RGBA, GL_FLOAT, nullptr, GL_LINEAR);
        s.lightVolumeDims = ld;
    }
    s.dims = d;
    s.occupancyDims = od;
    s.worldFromIndex = volume->worldFromIndex;
    s.hasVolume = true;
    s.checkGl("volume upload");
}

void Renderer::setMeshes(std::vector<MeshInstance> instances) {
    State& s = *mState;
    s.context.makeCurrent();
    const GlFunctions& gl = s.gl;
    for (const MeshInstance& inst : instances) {
        if (!inst.mesh) throw RenderError("mesh instance without a mesh");
        if (!inst.worldFromObject.matrix().allFinite())
            throw RenderError("mesh instance: worldFromObject must be finite");
        const Mesh& m = *inst.mesh;
        if (m.normals.size() != m.positions.size() ||
            (!m.uvs.empty() && m.uvs.size() != m.positions.size()) || m.indices.size() % 3)
            throw RenderError("mesh: normals/uvs must match the positions, indices triangles");
        for (uint32_t i : m.indices)
            if (i >= m.positions.size()) throw RenderError("mesh: index out of range");
        if (s.gpuMeshes.count(&m)) continue;
        GpuMesh g;
        gl.GenVertexArrays(1, &g.vao);
        gl.BindVertexArray(g.vao);
        gl.GenBuffers(4, g.buffers);
        std::vector<Eigen::Vector2f> uvs = m.uvs;
        if (uvs.empty()) uvs.assign(m.positions.size(), Eigen::Vector2f::Zero());
        auto upload = [&](int slot, int attrib, const void* data, std::size_t bytes, int comps) {
            gl.BindBuffer(GL_ARRAY_BUFFER, g.buffers[slot]);
            gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
            gl.VertexAttribPointer(attrib, comps, GL_FLOAT, GL_FALSE, 0, nullptr);
            gl.EnableVertexAttribArray(attrib);
        };
        upload(0, 0, m.positions.data(), m.positions.size() * sizeof(Eigen::Vector3f), 3);
        upload(1, 1, m.normals.data(), m.normals.size() * sizeof(Eigen::Vector3f), 3);
        upload(2, 2, uvs.data(), uvs.size() * sizeof(Eigen::Vector2f), 2);
        gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.buffers[3]);
        gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(uint32_t)),
                      m.indices.data(), GL_STATIC_DRAW);
        g.indexCount = static_cast<GLsizei>(m.indices.size());
        for (const Eigen::Vector3f& p : m.positions) g.bounds.extend(p);
        gl.BindVertexArray(0);
        s.gpuMeshes.emplace(&m, g);
    }
    for (const MeshInstance& inst : instances) {
        const auto& path = inst.material.texturePath;
        if (!path || s.textures.count(*path)) continue;
        cv::Mat img = cv::imread(*path, cv::IMREAD_COLOR);
        if (img.empty()) throw RenderError(*path + ": cannot read the texture");
        cv::Mat rgba;
        cv::cvtColor(img, rgba, cv::COLOR_BGR2RGBA);
        cv::flip(rgba, rgba, 0);  // GL's first row is the bottom (uv v = 0)
        GLuint t = s.makeTexture2D(GL_SRGB8_ALPHA8, rgba.cols, rgba.rows, GL_RGBA, GL_UNSIGNED_BYTE,
                                   GL_LINEAR);
        gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
        gl.TexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, rgba.cols, rgba.rows, 0, GL_RGBA,
                      GL_UNSIGNED_BYTE, rgba.data);
        s.textures.emplace(*path, t);
    }
    s.instances = std::move(instances);
    s.checkGl("mesh upload");
}

Image Renderer::render(const Camera& camera, const Lights& lights) {
    return renderFrame(camera, lights, false);
}
Image Renderer::renderLinear(const Camera& camera, const Lights& lights) {
    return renderFrame(camera, lights, true);
}

Image Renderer::renderFrame(const Camera& camera, const Lights& lights, bool linear) {
    State& s = *mState;
    const RenderSettings& rs = s.settings;
    const TransferFunction& tf = s.transfer;
    const auto tFrame = Clock::now();
    s.stats = FrameStats{};

    // --- Validate the inputs before touching GL.
    if (lights.spots.size() > std::size_t(Lights::kMaxSpotLights) ||
        lights.directionals.size() > std::size_t(Lights::kMaxDirectionalLights))
        throw RenderError("lights: at most " + std::to_string(Lights::kMaxSpotLights) +
                          " spot and " + std::to_string(Lights::kMaxDirectionalLights) +
                          " directional lights");
    std::vector<LightGpu> lg;
    for (const SpotLight& l : lights.spots) {
        checkFinite(l.position.allFinite(), "spot light position");
        checkFinite(l.direction.allFinite(), "spot light direction");
        checkFinite(l.colour.allFinite() && std::isfinite(l.intensity),
                    "spot light colour and intensity");
        checkFinite(std::isfinite(l.coneAngleDeg) && std::isfinite(l.falloff) &&
                        std::isfinite(l.sourceRadiusMm),
                    "spot light cone angle, falloff and source radius");
        if (l.direction.norm() == 0.0f) throw RenderError("lights: spot light direction is zero");
        if (!(l.coneAngleDeg > 0.0f && l.coneAngleDeg < 180.0f))
            throw RenderError("lights: spot cone angle must be in (0, 180) degrees");
        if (l.falloff < 0.0f || l.falloff > 1.0f || l.sourceRadiusMm < 0.0f || l.intensity < 0.0f)
            throw RenderError("lights: spot falloff must be in [0, 1], radius and intensity >= 0");
        LightGpu g;
        g.type = 0;
        g.position = l.position;
        g.direction = l.direction.normalized();
        g.radiance = l.colour * l.intensity;
        const float half = 0.5f * l.coneAngleDeg * std::numbers::pi_v<float> / 180.0f;
        g.cosOuter = std::cos(half);
        g.cosInner = std::max(std::cos(half * (1.0f - l.falloff)), g.cosOuter + 1e-6f);
        g.sourceRadius = l.sourceRadiusMm;
        g.wantsShadow = l.castsShadows;
        g.tanHalfFov = std::tan(std::min(half * 1.1f + 0.02f, 1.45f));
        lg.push_back(g);
    }
    for (const DirectionalLight& l : lights.directionals) {
        checkFinite(l.directionToLight.allFinite(), "directional light direction");
        checkFinite(l.colour.allFinite() && std::isfinite(l.intensity),
                    "directional light colour and intensity");
        if (l.directionToLight.norm() == 0.0f)
            throw RenderError("lights: directional light direction is zero");
        LightGpu g;
        g.type = 1;
        g.direction = l.directionToLight.normalized();
        g.radiance = l.colour * l.intensity;
        g.wantsShadow = l.castsShadows;
        lg.push_back(g);
    }
    checkFinite(lights.ambient.colour.allFinite() && std::isfinite(lights.ambient.intensity),
                "ambient light");
    const float aspect = float(rs.width) / float(rs.height);
    const Eigen::Matrix4f clipFromWorld = camera.clipFromWorld(aspect);
    const Eigen::Matrix4f worldFromClip = clipFromWorld.inverse();
    if (!worldFromClip.allFinite()) throw RenderError("camera: degenerate projection");

    s.context.makeCurrent();
    const GlFunctions& gl = s.gl;

    // --- Scene bounds (shadow frusta).
    Eigen::AlignedBox3f bounds;
    bool anyCaster = false;
    for (const MeshInstance& inst : s.instances) {
        const GpuMesh& g = s.gpuMeshes.at(inst.mesh);
        if (g.bounds.isEmpty()) continue;
        for (int c = 0; c < 8; ++c)
            bounds.extend(inst.worldFromObject *
                          g.bounds.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)));
        anyCaster = anyCaster || inst.material.castsShadow;
    }
    Eigen::Matrix4f indexFromWorld = Eigen::Matrix4f::Identity();
    if (s.hasVolume) {
        indexFromWorld = s.worldFromIndex.inverse().matrix();
        const Eigen::AlignedBox3f box(Eigen::Vector3f::Constant(-0.5f),
                                      s.dims.cast<float>() - Eigen::Vector3f::Constant(0.5f));
        for (int c = 0; c < 8; ++c)
            bounds.extend(s.worldFromIndex *
                          box.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)));
    }
    if (bounds.isEmpty()) bounds.extend(Eigen::Vector3f::Zero());

    // --- Pass 1: shadow maps over the shadow-casting meshes.
    auto t0 = Clock::now();
    gl.Enable(GL_DEPTH_TEST);
    gl.DepthFunc(GL_LESS);
    gl.DepthMask(GL_TRUE);
    for (std::size_t i = 0; i < lg.size(); ++i) {
        LightGpu& l = lg[i];
        Eigen::Matrix4f lightFromWorld, clipFromLight = Eigen::Matrix4f::Zero();
        if (l.type == 0) {
            float farMm = 0.0f;
            for (int c = 0; c < 8; ++c)
                farMm = std::max(
                    farMm,
                    (bounds.corner(static_cast<Eigen::AlignedBox3f::CornerType>(c)) - l.position)
                        .norm());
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
        l.shadowed = l.wantsShadow && anyCaster;
        if (!l.shadowed) continue;
        gl.BindFramebuffer(GL_FRAMEBUFFER, s.shadowFbo[i]);
        gl.Viewport(0, 0, rs.shadowMapSize, rs.shadowMapSize);
        gl.ClearDepth(1.0);
        gl.Clear(GL_DEPTH_BUFFER_BIT);
        ShaderProgram& p = *s.shadowProgram;
        p.use();
        p.set("uClipFromWorld", l.shadowClipFromWorld);
        p.set("uType", l.type);
        p.set("uLightPos", l.position);
        p.set("uDirToLight", l.direction);
        p.set("uOrigin", l.shadowOrigin);
        p.set("uFar", l.shadowFar);
        for (const MeshInstance& inst : s.instances) {
            if (!inst.material.castsShadow) continue;
            const GpuMesh& g = s.gpuMeshes.at(inst.mesh);
            p.set("uWorldFromObject", Eigen::Matrix4f(inst.worldFromObject.matrix()));
            gl.BindVertexArray(g.vao);
            gl.DrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
        }
    }
    gl.Finish();
    s.stats.shadowMapMs = msSince(t0);

    // --- Bind what the lighting shaders read.
    auto bindTex = [&](int unit, GLenum target, GLuint tex) {
        gl.ActiveTexture(GL_TEXTURE0 + unit);
        gl.BindTexture(target, tex);
    };
    bindTex(kUnitDensity, GL_TEXTURE_3D, s.hasVolume ? s.density : s.dummy3d);
    bindTex(kUnitOccupancy, GL_TEXTURE_3D, s.hasVolume ? s.occupancy : s.dummy3d);
    for (int i = 0; i < kMaxLights; ++i) {
        const bool sh = i < int(lg.size()) && lg[i].shadowed;
        bindTex(kUnitShadowDepth + i, GL_TEXTURE_2D, sh ? s.shadowDepth[i] : s.dummyDepth);
        gl.BindSampler(kUnitShadowDepth + i, s.samplerRaw);
        bindTex(kUnitShadowCompare + i, GL_TEXTURE_2D, sh ? s.shadowDepth[i] : s.dummyDepth);
        gl.BindSampler(kUnitShadowCompare + i, s.samplerCompare);
        bindTex(kUnitLightVolume + i, GL_TEXTURE_3D, s.hasVolume ? s.lightVolume[i] : s.dummy3d);
    }
    bindTex(kUnitInScatter, GL_TEXTURE_3D, s.hasVolume ? s.inScatter : s.dummy3d);
    bindTex(kUnitHighlight, GL_TEXTURE_3D, s.hasVolume ? s.highlight : s.dummy3d);
    auto setCommon = [&](ShaderProgram& p) {
        p.use();
        p.set("uLightCount", int(lg.size()));
        for (std::size_t i = 0; i < lg.size(); ++i) {
            const LightGpu& l = lg[i];
            const std::string k = "[" + std::to_string(i) + "]";
            p.set("uLightType" + k, l.type);
            p.set("uLightPos" + k, l.position);
            p.set("uLightDir" + k, l.direction);
            p.set("uLightRadiance" + k, l.radiance);
            p.set("uLightCosOuter" + k, l.cosOuter);
            p.set("uLightCosInner" + k, l.cosInner);
            p.set("uLightSourceRadius" + k, l.sourceRadius);
            p.set("uLightShadowed" + k, l.shadowed ? 1 : 0);
            p.set("uShadowClipFromWorld" + k, l.shadowClipFromWorld);
            p.set("uShadowOrigin" + k, l.shadowOrigin);
            p.set("uShadowFar" + k, l.shadowFar);
            p.set("uShadowTanHalfFov" + k, l.tanHalfFov);
            p.set("uShadowTexel" + k, 1.0f / float(rs.shadowMapSize));
        }
        p.set("uHasVolume", s.hasVolume ? 1 : 0);
        p.set("uDims", s.dims.cast<float>().eval());
        p.set("uOccBlock", float(rs.occupancyBlock));
        gl.Uniform3i(p.location("uOccDims"), s.occupancyDims.x(), s.occupancyDims.y(),
                     s.occupancyDims.z());
        p.set("uIndexFromWorld", indexFromWorld);
        p.set("uWorldFromIndex", Eigen::Matrix4f(s.worldFromIndex.matrix()));
        p.set("uAbsorption", tf.absorption);
        p.set("uScattering", tf.scattering);
        p.set("uCutoff", std::max(tf.densityCutoff, 1e-30f));
    };

    // --- Pass 2: the lamps' transmittance through the gel, once per frame.
    t0 = Clock::now();
    if (s.hasVolume && !lg.empty()) {
        ShaderProgram& p = *s.lightVolumeProgram;
        setCommon(p);
        p.set("uShadowStep", rs.shadowStepVoxels);
        p.set("uGain", tf.shadowGain);
        p.set("uMinT", rs.minTransmittance);
        const Eigen::Vector3i ld = s.lightVolumeDims;
        for (std::size_t i = 0; i < lg.size(); ++i) {
            p.set("uLight", int(i));
            gl.BindImageTexture(0, s.lightVolume[i], 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
            gl.DispatchCompute((ld.x() + 3) / 4, (ld.y() + 3) / 4, (ld.z() + 3) / 4);
        }
        gl.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        ShaderProgram& q = *s.inScatterProgram;
        setCommon(q);
        q.set("uEye", camera.eye);
        q.set("uAnisotropy", tf.anisotropy);
        q.set("uSpecular", tf.specular);
        q.set("uShininess", std::max(tf.shininess, 1.0f));
        q.set("uGradientFull", tf.gradientForFullSurface);
        gl.BindImageTexture(0, s.inScatter, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        gl.BindImageTexture(1, s.highlight, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA32F);
        gl.DispatchCompute((ld.x() + 3) / 4, (ld.y() + 3) / 4, (ld.z() + 3) / 4);
        gl.MemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        gl.Finish();
    }
    s.stats.lightVolumeMs = msSince(t0);

    // --- Pass 3: opaque meshes.
    t0 = Clock::now();
    const Eigen::Vector3f ambient = lights.ambient.colour * lights.ambient.intensity;
    gl.BindFramebuffer(GL_FRAMEBUFFER, s.opaqueFbo);
    gl.Viewport(0, 0, rs.width, rs.height);
    gl.ClearColor(rs.background.x(), rs.background.y(), rs.background.z(), rs.background.w());
    gl.ClearDepth(1.0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    if (!s.instances.empty()) {
        ShaderProgram& p = *s.meshProgram;
        setCommon(p);
        p.set("uClipFromWorld", clipFromWorld);
        p.set("uEye", camera.eye);
        p.set("uAmbient", ambient);
        p.set("uAmbientCoaxial", lights.ambient.coaxial ? 1 : 0);
        for (const MeshInstance& inst : s.instances) {
            const GpuMesh& g = s.gpuMeshes.at(inst.mesh);
            const SurfaceMaterial& m = inst.material;
            p.set("uWorldFromObject", Eigen::Matrix4f(inst.worldFromObject.matrix()));
            p.set("uNormalWorldFromObject",
                  Eigen::Matrix3f(inst.worldFromObject.linear().inverse().transpose()));
            p.set("uBaseColor", m.baseColor);
            p.set("uSpecular", m.specular);
            p.set("uShininess", std::max(m.shininess, 1.0f));
            p.set("uFundus", m.proceduralFundus ? 1 : 0);
            p.set("uFundusAxis", m.fundusAxis);
            const bool tex = m.texturePath.has_value();
            p.set("uHasTexture", tex ? 1 : 0);
            bindTex(kUnitMaterial, GL_TEXTURE_2D, tex ? s.textures.at(*m.texturePath) : s.dummy2d);
            gl.BindVertexArray(g.vao);
            gl.DrawElements(GL_TRIANGLES, g.indexCount, GL_UNSIGNED_INT, nullptr);
        }
    }
    gl.Finish();
    s.stats.meshMs = msSince(t0);

    // --- Pass 4: the gel over the opaque image.
    t0 = Clock::now();
    gl.Disable(GL_DEPTH_TEST);
    gl.BindFramebuffer(GL_FRAMEBUFFER, s.volumeFbo);
    gl.Viewport(0, 0, rs.width, rs.height);
    bindTex(kUnitOpaqueColor, GL_TEXTURE_2D, s.opaqueColor);
    bindTex(kUnitOpaqueDepth, GL_TEXTURE_2D, s.opaqueDepth);
    {
        const bool highlights = tf.specular > 0.0f && !lg.empty();
        ShaderProgram& p = highlights ? *s.volumeHighlightProgram : *s.volumeProgram;
        setCommon(p);
        p.set("uWorldFromClip", worldFromClip);
        const float tanY =
            std::tan(0.5f * camera.verticalFovDeg * std::numbers::pi_v<float> / 180.0f);
        const Eigen::Matrix3f worldRayFromNdc =
            camera.worldFromCamera().linear() *
            Eigen::Vector3f(tanY * aspect, tanY, 1.0f).asDiagonal();
        p.set("uWorldRayFromNdc", worldRayFromNdc);
        p.set("uEye", camera.eye);
        p.set("uViewport", Eigen::Vector2f(float(rs.width), float(rs.height)));
        p.set("uStep", rs.stepVoxels);
        p.set("uMinT", rs.minTransmittance);
        p.set("uAmbient", ambient);
        gl.BindVertexArray(s.emptyVao);
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
    }
    gl.Finish();
    s.stats.volumeMs = msSince(t0);

    // --- Pass 5: encode (8-bit sRGB) and read back, rows flipped to top-down.
    t0 = Clock::now();
    Image out;
    if (linear) {
        out.create(rs.height, rs.width, CV_32FC4);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, s.volumeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_RGBA, GL_FLOAT, out.data);
    } else {
        gl.BindFramebuffer(GL_FRAMEBUFFER, s.encodeFbo);
        bindTex(kUnitLinear, GL_TEXTURE_2D, s.volumeColor);
        s.encodeProgram->use();
        gl.BindVertexArray(s.emptyVao);
        gl.DrawArrays(GL_TRIANGLES, 0, 3);
        out.create(rs.height, rs.width, CV_8UC4);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, s.encodeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT0);
        gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_RGBA, GL_UNSIGNED_BYTE, out.data);
    }
    if (rs.countSamples && s.hasVolume) {
        cv::Mat samples(rs.height, rs.width, CV_32FC1);
        gl.BindFramebuffer(GL_READ_FRAMEBUFFER, s.volumeFbo);
        gl.ReadBuffer(GL_COLOR_ATTACHMENT1);
        gl.ReadPixels(0, 0, rs.width, rs.height, GL_RED, GL_FLOAT, samples.data);
        s.stats.volumeSamples = cv::sum(samples)[0];
    }
    gl.BindFramebuffer(GL_FRAMEBUFFER, 0);
    cv::flip(out, out, 0);
    s.checkGl("render");
    s.stats.readbackMs = msSince(t0);
    s.stats.totalMs = msSince(tFrame);
    return out;
}

}  // namespace vitreo::render
