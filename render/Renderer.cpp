// The renderer's state and its frame: validation of the inputs, the uploads, and the passes
// of render/impl/ in order (shadow maps, light volumes, meshes, gel march, read-back, labels).
#include "render/Renderer.h"

#include <cmath>
#include <sstream>
#include <string>

#include "render/Error.h"
#include "render/impl/Frame.h"
#include "render/impl/GlObjects.h"
#include "render/impl/LabelPass.h"
#include "render/impl/LightVolumePass.h"
#include "render/impl/LightingInputs.h"
#include "render/impl/MaterialTextures.h"
#include "render/impl/MeshPass.h"
#include "render/impl/Readback.h"
#include "render/impl/ShadowPass.h"
#include "render/impl/Timing.h"
#include "render/impl/VolumePass.h"

namespace vitreo::render {

namespace {

using impl::Clock;
using impl::msSince;

void validate(const RenderSettings& rs) {
    if (rs.width <= 0 || rs.height <= 0 || rs.width > 16384 || rs.height > 16384) {
        std::ostringstream msg;
        msg << "image size must be between 1x1 and 16384x16384, got " << rs.width << "x"
            << rs.height;
        throw ValueError(msg.str());
    }
    if (!(rs.stepVoxels > 0.0f) || !(rs.shadowStepVoxels > 0.0f) || !std::isfinite(rs.stepVoxels) ||
        !std::isfinite(rs.shadowStepVoxels))
        throw ValueError("step sizes must be positive and finite");
    if (rs.shadowMapSize < 16 || rs.shadowMapSize > 8192)
        throw ValueError("shadow map size must be in [16, 8192]");
    if (rs.areaLightSamples < 0 || rs.areaLightSamples > impl::kMaxAreaSamples)
        throw ValueError("area light samples must be in [0, " +
                         std::to_string(impl::kMaxAreaSamples) + "]");
    if (rs.lightVolumeMaxDim < 4 || rs.occupancyBlock < 1)
        throw ValueError("light volume resolution must be >= 4 and occupancy block >= 1");
}

// What the shadow maps are drawn from, as numbers (equal keys, equal maps): each light's
// place, aim and reach, and the shadow casters with their placements; the scene's bounds, which
// set the frusta, from every mesh and the gel's box.
std::vector<double> shadowMapKey(const std::vector<impl::GpuLight>& lights,
                                 const std::vector<impl::MeshDraw>& meshes,
                                 const impl::GpuVolume& volume) {
    std::vector<double> k;
    auto put = [&](const auto& m) {
        for (Eigen::Index i = 0; i < m.size(); ++i) k.push_back(double(m.data()[i]));
    };
    for (const impl::GpuLight& l : lights) {
        k.insert(k.end(), {double(l.type), double(l.wantsShadow), double(l.tanHalfFov),
                           double(l.sourceRadius)});
        put(l.position);
        put(l.direction);
    }
    for (const impl::MeshDraw& m : meshes) {
        k.insert(k.end(), {double(m.mesh->generation), double(m.material.castsShadow)});
        put(m.worldFromObject.matrix());
    }
    k.push_back(double(volume.present));
    if (volume.present) {
        put(volume.dims);
        put(volume.worldFromIndex.matrix());
    }
    return k;
}

void validate(const std::vector<MeshInstance>& instances) {
    for (const MeshInstance& inst : instances) {
        if (!inst.mesh) throw ValueError("mesh instance without a mesh");
        if (!inst.worldFromObject.matrix().allFinite())
            throw ValueError("mesh instance: worldFromObject must be finite");
        const Mesh& m = *inst.mesh;
        if (m.normals.size() != m.positions.size() ||
            (!m.uvs.empty() && m.uvs.size() != m.positions.size()) || m.indices.size() % 3)
            throw ValueError("mesh: normals/uvs must match the positions, indices triangles");
        for (uint32_t i : m.indices)
            if (i >= m.positions.size()) throw ValueError("mesh: index out of range");
    }
}

}  // namespace

struct Renderer::State {
    GlContext& context;
    const impl::GlFunctions& gl;
    RenderSettings settings;
    TransferFunction transfer;
    FrameStats stats;

    std::unique_ptr<impl::ShaderPrograms> programs;
    impl::FrameTargets targets;
    impl::GpuVolume volume;
    impl::GpuMeshCache meshCache;
    impl::MaterialTextures textures;
    std::vector<impl::MeshDraw> meshes;
    // What the last frame's shadow maps and light volumes were made from (empty: nothing
    // valid); what changed in the gel since is GpuVolume's.
    std::vector<double> shadowKey, lightKey, inScatterKey;

    State(GlContext& c, RenderSettings s) : context(c), gl(c.gl()), settings(std::move(s)) {}
};

Renderer::Renderer(GlContext& context, RenderSettings settings)
    : mState(std::make_unique<State>(context, std::move(settings))) {
    State& s = *mState;
    validate(s.settings);
    context.makeCurrent();
    s.programs = std::make_unique<impl::ShaderPrograms>(s.gl);
    s.targets = impl::createFrameTargets(s.gl, s.settings);
    impl::checkGl(s.gl, "renderer set-up");
}

Renderer::~Renderer() {
    State& s = *mState;
    try {
        s.context.makeCurrent();
    } catch (...) {
        return;  // the context is gone; GL objects went with it
    }
    s.meshCache.release(s.gl);
    s.textures.release(s.gl);
    impl::destroyFrameTargets(s.gl, s.targets);
    s.volume.release(s.gl);
    s.programs.reset();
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
        throw ValueError("transfer function: absorption and scattering must be finite and >= 0");
    if (!(std::abs(transfer.anisotropy) <= 0.95f))
        throw ValueError("transfer function: anisotropy must be in [-0.95, 0.95]");
    if (!std::isfinite(transfer.densityCutoff) || !std::isfinite(transfer.specular) ||
        !std::isfinite(transfer.shininess) || !(transfer.gradientForFullSurface > 0.0f) ||
        !std::isfinite(transfer.shadowGain) || transfer.shadowGain < 0.0f)
        throw ValueError(
            "transfer function: cutoff, specular, shininess, gradient and gain "
            "must be finite (gradient > 0, gain >= 0)");
    mState->transfer = transfer;
}

void Renderer::setVolume(const VolumeData* volume) {
    State& s = *mState;
    s.context.makeCurrent();
    if (!volume || volume->empty()) {
        s.volume.present = false;
        return;
    }
    // The march skips the quads of four steps whose middle lies in an empty block, before the
    // gel and after it; a quad's samples lie up to two steps from its middle and read a voxel
    // around them (shaders/volume.frag).
    const int apron = 1 + int(std::ceil(2.0f * s.settings.stepVoxels));
    s.volume.upload(s.gl, *volume, s.settings.occupancyBlock, apron, s.settings.lightVolumeMaxDim);
}

void Renderer::setMeshes(std::vector<MeshInstance> instances) {
    State& s = *mState;
    validate(instances);
    s.context.makeCurrent();
    // Textures first: a file that cannot be read leaves the meshes as they were.
    s.textures.load(s.gl, instances);
    const std::vector<const impl::GpuMesh*> gpu = s.meshCache.update(s.gl, instances);
    s.meshes.clear();
    for (std::size_t i = 0; i < instances.size(); ++i) {
        const MeshInstance& inst = instances[i];
        s.meshes.push_back({gpu[i], inst.worldFromObject, inst.material,
                            s.textures.of(inst.material), inst.labelId});
    }
    impl::checkGl(s.gl, "mesh upload");
}

Image Renderer::render(const Camera& camera, const Lights& lights, PixelLabels* labels) {
    return renderFrame(camera, lights, false, labels);
}
Image Renderer::renderLinear(const Camera& camera, const Lights& lights, PixelLabels* labels) {
    return renderFrame(camera, lights, true, labels);
}

Image Renderer::renderFrame(const Camera& camera, const Lights& lights, bool linear,
                            PixelLabels* labels) {
    State& s = *mState;
    const auto tFrame = Clock::now();
    s.stats = FrameStats{};
    impl::Frame f{s.gl,
                  s.settings,
                  s.transfer,
                  camera,
                  lights.ambient,
                  lights.interreflection,
                  *s.programs,
                  s.targets,
                  s.volume,
                  s.meshes,
                  impl::gpuLights(lights)};
    f.aspect = float(s.settings.width) / float(s.settings.height);
    f.labels = labels != nullptr;
    f.clipFromWorld = camera.clipFromWorld(f.aspect);
    f.worldFromClip = f.clipFromWorld.inverse();
    if (!f.worldFromClip.allFinite()) throw ValueError("camera: degenerate projection");
    if (s.volume.present) f.indexFromWorld = s.volume.worldFromIndex.inverse().matrix();

    s.context.makeCurrent();
    // Work not done twice: the shadow maps when neither the lights nor the casters moved, the
    // light volumes when the gel and its optics did not change either (a second camera on the
    // same scene: the stereo microscope's other eye), and where only part of the gel changed,
    // only the light voxels whose rays towards the lamps cross it; the in-scatter towards the
    // eye likewise while the eye holds, else all of it.
    std::vector<double> shadowKey = shadowMapKey(f.lights, s.meshes, s.volume);
    const bool drawShadows = s.shadowKey.empty() || shadowKey != s.shadowKey;
    std::vector<double> lightKey = shadowKey;
    for (const Eigen::Vector3f& v : {s.transfer.absorption, s.transfer.scattering})
        lightKey.insert(lightKey.end(), {double(v.x()), double(v.y()), double(v.z())});
    lightKey.insert(lightKey.end(),
                    {double(s.transfer.anisotropy), double(s.transfer.similarityTransport),
                     double(s.transfer.densityCutoff), double(s.transfer.shadowGain)});
    const impl::LightVolumeWork lightWork =
        s.lightKey.empty() || lightKey != s.lightKey || s.volume.allChanged
            ? impl::LightVolumeWork::Full
        : s.volume.changed.isEmpty() ? impl::LightVolumeWork::Reuse
                                     : impl::LightVolumeWork::Partial;
    // The in-scatter towards the eye: the light volumes' work where the eye and the gel's
    // reflection did not change either, else all of it.
    std::vector<double> inScatterKey = lightKey;
    inScatterKey.insert(
        inScatterKey.end(),
        {double(camera.eye.x()), double(camera.eye.y()), double(camera.eye.z()),
         double(s.transfer.specular), double(s.transfer.shininess),
         double(s.transfer.gradientForFullSurface), double(s.transfer.vdbRenderPhase)});
    const impl::LightVolumeWork inScatterWork =
        !s.inScatterKey.empty() && inScatterKey == s.inScatterKey ? lightWork
                                                                  : impl::LightVolumeWork::Full;
    // Invalid until the passes have run.
    s.shadowKey.clear();
    s.lightKey.clear();
    s.inScatterKey.clear();
    for (std::size_t i = 0; i < f.lights.size(); ++i)
        if (impl::wantsAreaShadow(f.lights[i], s.settings))
            impl::ensureAreaShadowMaps(s.gl, s.targets, int(i), s.settings);
    auto t0 = Clock::now();
    impl::renderShadowMaps(f, drawShadows);
    s.stats.shadowMapMs = msSince(t0);
    s.stats.shadowMapsReused = !drawShadows;
    s.shadowKey = std::move(shadowKey);
    impl::bindLightingTextures(f);
    t0 = Clock::now();
    impl::computeLightVolumes(f, lightWork, inScatterWork);
    if (s.volume.present) s.volume.markLightVolumesMade();
    s.stats.lightVolumeMs = msSince(t0);
    s.stats.lightVolumesReused = lightWork == impl::LightVolumeWork::Reuse;
    s.stats.lightVolumesPartial = lightWork == impl::LightVolumeWork::Partial;
    s.lightKey = std::move(lightKey);
    s.inScatterKey = std::move(inScatterKey);
    t0 = Clock::now();
    impl::renderMeshes(f);
    s.stats.meshMs = msSince(t0);
    t0 = Clock::now();
    impl::marchVolume(f);
    s.stats.volumeMs = msSince(t0);
    t0 = Clock::now();
    Image out = impl::readBack(f, linear, s.stats);
    s.stats.readbackMs = msSince(t0);
    if (labels) {
        t0 = Clock::now();
        *labels = impl::renderLabels(f);
        s.stats.labelMs = msSince(t0);
    }
    s.stats.totalMs = msSince(tFrame);
    return out;
}

}  // namespace vitreo::render
