#include "tools/scene/SceneRenderer.h"

#include "core/Error.h"
#include "tools/common/StderrCapture.h"
#include "tools/scene/VolumeFromGrid.h"

namespace vitreo {

SceneRenderer::SceneRenderer(const Scene& scene, render::GlBackend backend, int width, int height)
    : mScene(scene), mWidth(width), mHeight(height) {
    mContext = render::createGlContext(backend, 16, 16);
    render::RenderSettings settings;
    settings.width = width;
    settings.height = height;
    settings.stepVoxels = float(scene.render.stepVoxels);
    settings.shadowMapSize = scene.render.shadowMapSize;
    mRenderer = std::make_unique<render::Renderer>(*mContext, settings);
    mMeshes = buildEyeMeshes(scene);
    updateGelOptics();
    // Uploads the eye, and so decodes its textures (the fundus image), now: a file that fails
    // fails before the caller creates any output.
    try {
        withStderrCaptured([&] { mRenderer->setMeshes(mMeshes.eye); }, "the image decoder");
    } catch (const InputError& e) {
        if (scene.eye.fundus == "procedural") throw;
        throw InputError(scene.file.string() + ": /eye/fundus_image: " + e.what());
    }
}

void SceneRenderer::updateGelOptics() {
    const VitreousSpec& v = mScene.vitreous;
    // Extinction sigma_t = extinction_per_mm * density (Beer-Lambert); a share `albedo` of it
    // scatters, tinted by the gel's colour, the rest is absorbed.
    render::TransferFunction tf;
    const Eigen::Vector3f color = v.color.cast<float>();
    const float sigmaT = float(v.extinctionPerMm);
    tf.scattering = sigmaT * float(v.albedo) * color;
    tf.absorption = Eigen::Vector3f::Constant(sigmaT) - tf.scattering;
    tf.specular = float(v.specular);
    tf.anisotropy = 0.3f;  // the vitreous scatters forward, so the lamp's cone glows
    mRenderer->setTransferFunction(tf);
}

SceneRenderer::~SceneRenderer() = default;

render::Camera SceneRenderer::camera(double timeS) const {
    const CameraKey c = cameraAt(mScene.camera, timeS);
    return render::Camera::lookAt(c.positionMm.cast<float>(), c.targetMm.cast<float>(),
                                  c.up.cast<float>(), float(c.fovDeg));
}

render::Lights SceneRenderer::lights(const std::vector<PoseKey>& poses) const {
    render::Lights lights;
    for (std::size_t i = 0; i < mScene.instruments.size() && i < poses.size(); ++i) {
        const InstrumentSpec& t = mScene.instruments[i];
        if (!t.lamp || int(lights.spots.size()) >= render::Lights::kMaxSpotLights) continue;
        render::SpotLight spot;
        spot.position = poses[i].tipMm.cast<float>();
        spot.direction = poses[i].direction.cast<float>();
        spot.coneAngleDeg = float(t.lamp->coneAngleDeg);
        spot.falloff = float(t.lamp->falloff);
        spot.intensity = float(t.lamp->intensity);
        spot.colour = t.lamp->color.cast<float>();
        spot.sourceRadiusMm = float(t.lamp->sourceSizeMm / 2);
        lights.spots.push_back(spot);
    }
    lights.ambient.coaxial = true;
    lights.ambient.intensity = float(mScene.render.microscopeLight);
    return lights;
}

render::Image SceneRenderer::renderFrame(const openvdb::FloatGrid* density,
                                         const std::vector<PoseKey>& poses, double timeS,
                                         bool linear) {
    std::vector<render::MeshInstance> instances = mMeshes.eye;
    for (std::size_t i = 0;
         mInstrumentsVisible && i < mScene.instruments.size() && i < poses.size(); ++i) {
        const InstrumentSpec& t = mScene.instruments[i];
        render::MeshInstance m;
        m.mesh = mMeshes.instruments[i];
        m.worldFromObject = instrumentWorldFromObject(t, poses[i]);
        m.material.baseColor = t.color.cast<float>();
        m.material.specular = 0.6f;
        m.material.shininess = 48;
        // The light pipe carries the lamp at its tip: it does not shadow its own light.
        m.material.castsShadow = mInstrumentShadows && t.castsShadow && !t.lamp;
        instances.push_back(m);
    }
    mRenderer->setMeshes(std::move(instances));
    render::VolumeData volume;
    if (density) volume = volumeFromGrid(*density);
    mRenderer->setVolume(volume.empty() ? nullptr : &volume);
    return linear ? mRenderer->renderLinear(camera(timeS), lights(poses))
                  : mRenderer->render(camera(timeS), lights(poses));
}

}  // namespace vitreo
