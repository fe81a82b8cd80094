// A small full scene (gel sphere, eyeball, two instruments, the lamp) shared by the
// determinism and backend tests and the benchmark.
#pragma once

#include <cmath>

#include "render/Renderer.h"

namespace vitreo::render::test {

/// Gel filling a 12 mm globe: a soft vitreous with a denser cortex (its surface gives the
/// gradient highlights) and a liquefied pocket, n^3 voxels.
inline VolumeData gelVolume(int n) {
    Eigen::Affine3f worldFromIndex = Eigen::Affine3f::Identity();
    const float voxelMm = 24.0f / float(n);
    worldFromIndex.scale(voxelMm);
    worldFromIndex.pretranslate(Eigen::Vector3f::Constant(-0.5f * voxelMm * float(n - 1)));
    VolumeData v = VolumeData::filled({n, n, n}, 0.0f, worldFromIndex);
    for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                const Eigen::Vector3f p = worldFromIndex * Eigen::Vector3f(x, y, z);
                const float r = p.norm();
                if (r > 11.5f) continue;
                float d = 0.3f + 0.7f * std::clamp((r - 9.5f) / 1.5f, 0.0f, 1.0f);
                if ((p - Eigen::Vector3f(2.0f, 1.0f, -3.0f)).norm() < 3.0f) d *= 0.1f;
                d *= 0.85f + 0.15f * std::sin(p.x() * 1.7f) * std::cos(p.y() * 1.3f);
                v.at(x, y, z) = d;
            }
    v.maxDensity = 1.0f;
    return v;
}

struct FullScene {
    Mesh eyeball = makeSphere(12.0f, 96, 48);
    Mesh shaft = makeCylinder(0.45f, 14.0f, 24);
    VolumeData gel;
    TransferFunction transfer;
    std::vector<MeshInstance> meshes;
    Lights lights;
    Camera camera;

    explicit FullScene(int gridSize) : gel(gelVolume(gridSize)) {
        transfer.absorption = {0.02f, 0.025f, 0.03f};
        transfer.scattering = {0.05f, 0.05f, 0.05f};
        transfer.anisotropy = 0.6f;
        transfer.specular = 0.6f;
        transfer.shininess = 30.0f;
        MeshInstance globe;
        globe.mesh = &eyeball;
        // A fundus-like texture about the posterior pole, for the texture lookups a fundus costs.
        auto fundus = std::make_shared<TextureImage>();
        fundus->width = fundus->height = 512;
        fundus->rgba.resize(512 * 512 * 4);
        for (int y = 0; y < 512; ++y)
            for (int x = 0; x < 512; ++x) {
                std::uint8_t* px = &fundus->rgba[std::size_t(y * 512 + x) * 4];
                px[0] = std::uint8_t(160 + (x ^ y) % 64);
                px[1] = 70;
                px[2] = 40;
                px[3] = 255;
            }
        globe.material.textureImage = fundus;
        globe.material.mapping = TextureMapping::AboutPole;
        globe.material.castsShadow = false;
        globe.material.specular = 0.05f;
        meshes.push_back(globe);
        // Light pipe and vitrector entering through the pars plana towards the posterior pole.
        auto instrument = [&](const Eigen::Vector3f& tip, const Eigen::Vector3f& entry) {
            MeshInstance m;
            m.mesh = &shaft;
            const Eigen::Vector3f axis = (entry - tip).normalized();
            m.worldFromObject = Eigen::Translation3f(tip) *
                                Eigen::Quaternionf::FromTwoVectors(Eigen::Vector3f::UnitZ(), axis);
            m.material.baseColor = {0.7f, 0.7f, 0.72f};
            m.material.specular = 0.6f;
            m.material.shininess = 60.0f;
            return m;
        };
        const Eigen::Vector3f pipeTip(-3.0f, 2.0f, -2.0f), pipeEntry(-9.0f, 6.0f, 6.5f);
        meshes.push_back(instrument(pipeTip, pipeEntry));
        meshes.push_back(instrument({2.0f, -1.0f, -6.0f}, {9.0f, -6.0f, 6.0f}));
        SpotLight lamp;
        lamp.position = pipeTip - 0.1f * (pipeEntry - pipeTip).normalized();
        lamp.direction = Eigen::Vector3f(0.4f, -0.3f, -1.0f);
        lamp.coneAngleDeg = 80.0f;
        lamp.falloff = 0.3f;
        lamp.intensity = 60.0f;
        lamp.colour = {1.0f, 0.95f, 0.85f};
        lamp.sourceRadiusMm = 0.3f;
        lights.spots.push_back(lamp);
        lights.ambient.intensity = 0.03f;
        lights.ambient.coaxial = true;
        // From inside the globe (a wide-angle viewing system): every pixel marches the gel.
        camera = Camera::lookAt({0, 0, 9}, {0, 0, -12}, {0, 1, 0}, 60.0f);
    }

    void load(Renderer& r) const {
        r.setTransferFunction(transfer);
        r.setVolume(&gel);
        r.setMeshes(meshes);
    }
};

}  // namespace vitreo::render::test
