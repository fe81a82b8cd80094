#include "tools/scene/SceneRenderer.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/Error.h"
#include "tools/scene/VolumeFromGrid.h"

namespace vitreo {

SceneRenderer::SceneRenderer(const Scene& scene, render::GlBackend backend, int width, int height)
    : mScene(scene), mWidth(width), mHeight(height) {
    mContext = render::createGlContext(backend, 16, 16);
    render::RenderSettings settings;
    settings.width = width;
    settings.height = height;
    if (scene.projection == CameraProjection::WideAngle) {
        // A pinhole renders the lens's field into a square whose centre has at least the lens's
        // pixels per radian (r = f tan theta against r = R theta / theta_max), then the image
        // is resampled through the lens.
        double widest = 0;
        for (const CameraKey& k : scene.camera) widest = std::max(widest, k.fovDeg);
        const WideAngleLens lens{widest, width, height};
        const double t = lens.halfFieldRad();
        mSquare = int(std::ceil(2.0 * lens.radiusPx() * std::tan(t) / t));
        settings.width = settings.height = mSquare;
    }
    settings.stepVoxels = float(scene.render.stepVoxels);
    settings.shadowMapSize = scene.render.shadowMapSize;
    mRenderer = std::make_unique<render::Renderer>(*mContext, settings);
    mMeshes = buildEyeMeshes(scene);
    updateGelOptics();
    mRenderer->setMeshes(mMeshes.eye);  // the fundus photograph was decoded with the meshes
}

void SceneRenderer::updateEye() {
    mMeshes = buildEyeMeshes(mScene);
    updateGelOptics();  // the globe's extinction
    mRenderer->setMeshes(mMeshes.eye);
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
    tf.anisotropy = float(v.anisotropy);
    // The gel's multiple scattering (scenes/README.md): about a fifth of its glow.
    tf.similarityTransport = true;
    mRenderer->setTransferFunction(tf);
    // The light exchanged between the globe's walls crosses the gel, at its full density, with
    // the attenuation the similarity relation gives it.
    mMeshes.globe.extinctionPerMm = tf.absorption + (1.0f - tf.anisotropy) * tf.scattering;
}

SceneRenderer::~SceneRenderer() = default;

render::Camera SceneRenderer::camera(double timeS, StereoView view) const {
    const CameraKey c = stereoViewOf(cameraAt(mScene.camera, timeS), mScene.stereo, view);
    // Through the lens, the pinhole's square image spans the lens's field from side to side.
    return render::Camera::lookAt(c.positionMm.cast<float>(), c.targetMm.cast<float>(),
                                  c.up.cast<float>(), float(c.fovDeg));
}

std::optional<WideAngleLens> SceneRenderer::lens(double timeS) const {
    if (mScene.projection != CameraProjection::WideAngle) return std::nullopt;
    return WideAngleLens{cameraAt(mScene.camera, timeS).fovDeg, mWidth, mHeight};
}

render::Image SceneRenderer::throughLens(const render::Image& square, const WideAngleLens& lens) {
    auto it = mLensMaps.find(lens.fovDeg);
    if (it == mLensMaps.end()) {
        // For each output pixel centre: its direction through the lens, and where the pinhole
        // drew that direction (x / -z = tan theta_max at the square's sides); -1 outside the
        // lens's circle, which the resampling leaves opaque black (nothing is seen there).
        cv::Mat mapX(mHeight, mWidth, CV_32F), mapY(mHeight, mWidth, CV_32F);
        const double tanMax = std::tan(lens.halfFieldRad()), half = 0.5 * mSquare;
        for (int r = 0; r < mHeight; ++r)
            for (int c = 0; c < mWidth; ++c) {
                const auto d = lens.directionOf({c + 0.5, r + 0.5});
                float x = -1, y = -1;
                if (d && d->z() < 0) {
                    x = float(half + half * (d->x() / -d->z()) / tanMax - 0.5);
                    y = float(half - half * (d->y() / -d->z()) / tanMax - 0.5);
                }
                mapX.at<float>(r, c) = x;
                mapY.at<float>(r, c) = y;
            }
        it = mLensMaps.emplace(lens.fovDeg, std::make_pair(mapX, mapY)).first;
    }
    render::Image out;
    const double opaque = square.depth() == CV_8U ? 255.0 : 1.0;
    cv::remap(square, out, it->second.first, it->second.second, cv::INTER_LINEAR,
              cv::BORDER_CONSTANT, cv::Scalar(0, 0, 0, opaque));
    return out;
}

namespace {

// Photometric units: a lamp of I cd lights a surface d mm away with E = I / d^2 cd/mm^2 =
// 1e6 I / d^2 lux, which a Lambertian surface of albedo a reflects as a luminance a E / pi
// cd/m^2; the renderer's images are luminance / white_luminance.
constexpr double kMm2PerM2 = 1e6;

// The lamp's intensity on its axis (cd): given, or its flux over the solid angle its profile
// fills, Omega = int I(theta) / I0 dOmega: 2 pi / (n + 1) for cos^n, by quadrature for the cone.
double axisIntensityCd(const LampSpec& lamp, const render::SpotLight& spot) {
    if (lamp.intensityCd) return *lamp.intensityCd;
    double omega;
    if (spot.profile == render::SpotProfile::CosineLobe) {
        omega = 2 * M_PI / (spot.exponent + 1);
    } else {
        const double outer = spot.coneAngleDeg * M_PI / 360;
        constexpr int kSteps = 4096;
        omega = 0;
        for (int k = 0; k < kSteps; ++k) {
            const double theta = (k + 0.5) * outer / kSteps;
            omega += 2 * M_PI * render::spotProfile(spot, float(std::cos(theta))) *
                     std::sin(theta) * outer / kSteps;
        }
    }
    return lamp.fluxLm / omega;
}

// The colour scaled to a luminance (Rec. 709 weights) of 1, so that the flux is the lamp's.
Eigen::Vector3f unitLuminance(const Eigen::Vector3d& c) {
    const double y = 0.2126 * c.x() + 0.7152 * c.y() + 0.0722 * c.z();
    return (y > 0 ? c / y : c).cast<float>();
}

}  // namespace

render::Lights SceneRenderer::lights(const std::vector<PoseKey>& poses) const {
    const double toDisplay = 1.0 / mScene.render.whiteLuminance;
    render::Lights lights;
    for (std::size_t i = 0; i < mScene.instruments.size() && i < poses.size(); ++i) {
        const InstrumentSpec& t = mScene.instruments[i];
        if (!t.lamp || int(lights.spots.size()) >= render::Lights::kMaxSpotLights) continue;
        render::SpotLight spot;
        spot.position = poses[i].tipMm.cast<float>();
        spot.direction = poses[i].direction.cast<float>();
        const LampSpec& lamp = *t.lamp;
        spot.profile = lamp.cone ? render::SpotProfile::Cone : render::SpotProfile::CosineLobe;
        spot.coneAngleDeg = float(lamp.coneAngleDeg);
        spot.falloff = float(lamp.falloff);
        spot.exponent = lamp.exponent ? float(*lamp.exponent)
                                      : render::cosineLobeExponent(float(lamp.coneAngleDeg));
        spot.intensity = float(axisIntensityCd(lamp, spot) * kMm2PerM2 * toDisplay);
        spot.colour = unitLuminance(lamp.color);
        spot.sourceRadiusMm = float(t.lamp->sourceSizeMm / 2);
        lights.spots.push_back(spot);
    }
    lights.ambient.coaxial = true;
    lights.ambient.intensity = float(mScene.render.microscopeLux * toDisplay);
    return lights;
}

render::Image SceneRenderer::renderFrame(const openvdb::FloatGrid* density,
                                         const std::vector<PoseKey>& poses, double timeS,
                                         bool linear, StereoView view,
                                         render::PixelLabels* labels) {
    const std::optional<WideAngleLens> wideAngle = lens(timeS);
    if (labels && wideAngle)
        throw ValueError("labels need a perspective camera (the wide-angle lens has no K)");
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
        m.labelId = instrumentLabel(i);
        instances.push_back(m);
    }
    render::Lights frameLights = lights(poses);
    if (mScene.render.interreflection)
        frameLights.interreflection =
            render::interreflectedIrradiance(mMeshes.globe, frameLights.spots, instances);
    mRenderer->setMeshes(std::move(instances));
    render::VolumeData volume;
    if (density) volume = volumeFromGrid(*density);
    mRenderer->setVolume(volume.empty() ? nullptr : &volume);
    render::Image image = linear ? mRenderer->renderLinear(camera(timeS, view), frameLights, labels)
                                 : mRenderer->render(camera(timeS, view), frameLights, labels);
    if (wideAngle) return throughLens(image, *wideAngle);
    return image;
}

}  // namespace vitreo
