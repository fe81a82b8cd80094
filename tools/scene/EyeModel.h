// The eye's surfaces for the renderer: the retina (inner surface of the globe, procedural
// fundus), the outer sclera, the iris and optionally the lens, with the scene's cutaway applied;
// and the instruments' meshes placed at their poses.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/Interreflection.h"
#include "render/Mesh.h"
#include "tools/scene/Scene.h"

namespace vitreo {

/// The numbers of the label images (`vitreo render --labels`, frame_NNNN_mask.png): 0 where no
/// surface is seen, instrument i of the scene (from 0) is i + 1, the eye's parts from 1000; the
/// Gel bit is added where the gel in front of the surface is more opaque than the threshold.
enum class LabelId : std::uint16_t {
    None = 0,
    FirstInstrument = 1,
    Retina = 1000,
    Sclera = 1001,
    Iris = 1002,
    Lens = 1003,
    Gel = 0x8000,
};
inline std::uint16_t instrumentLabel(std::size_t instrument) {
    return std::uint16_t(std::size_t(LabelId::FirstInstrument) + instrument);
}

/// Meshes owned together with the instances that point into them.
struct EyeMeshes {
    std::vector<std::unique_ptr<render::Mesh>> meshes;
    std::vector<render::MeshInstance> eye;         // static
    std::vector<const render::Mesh*> instruments;  // one per scene instrument
    /// The retina's sphere with its albedo, open where the shell is (the front, the cutaway).
    render::SphericalEnclosure globe;
};

/// Builds the eye's meshes and loads (through assimp) or generates each instrument's mesh.
EyeMeshes buildEyeMeshes(const Scene& scene);

/// worldFromObject of an instrument mesh (tip at the origin, shaft along +z, 1 mm diameter,
/// 30 mm long; see MakeMeshesCommand.cpp) at `pose`, scaled to the instrument's size.
/// Whether the eye's opaque wall (the sclera and the retina's shell, open at the front for the
/// view through the pupil, and where a cutaway removes it) lies across the segment from `from`
/// to `to` (world mm; `to` inside the globe, a point of the retina counting as inside).
bool eyeWallHides(const EyeSpec& eye, const Eigen::Vector3d& from, const Eigen::Vector3d& to);

Eigen::Affine3f instrumentWorldFromObject(const InstrumentSpec& spec, const PoseKey& pose);

}  // namespace vitreo
