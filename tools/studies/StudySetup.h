// The study scene and what the study's parameters act on in it: the handles read from the scene
// once (makeStudySetup), a configuration checked (validateConfig) and applied (applyConfig).
#pragma once

#include <Eigen/Core>
#include <cstddef>

#include "tools/scene/Scene.h"
#include "tools/studies/StudyParams.h"

namespace vitreo {

/// What the parameters act on in a scene: the vitrector (whose tip height is swept) and the
/// light pipe carrying the lamp; the posterior pole P = (0, 0, -R) with the retina's inward
/// normal n = +z there; the retina point the lamp aims at and the side of its offset; and each
/// parameter's value as the scene has it (the default of parameters not swept).
struct StudySetup {
    Scene scene;
    std::size_t vitrector = 0, lightPipe = 0;
    double retinaRadiusMm = 0;
    Eigen::Vector3d pole, normal;
    Eigen::Vector3d lampAim;     // on the retina
    Eigen::Vector3d lampSide;    // unit, perpendicular to the aim's normal: toward the lamp
    double extinctionPerMm = 0;  // the scene's, scaled by `density`
    StudyValues defaults{};
};
/// Reads the study's handles from a scene. Throws InputError naming the scene when it has no
/// vitrector or no lamp.
StudySetup makeStudySetup(Scene scene);

/// Checks a configuration before anything renders: the tip inside the eye and not into the
/// retina, the lamp inside the globe, angles and sizes in range, the tip and its shadow in view.
/// Throws UsageError naming the configuration, the parameter and its value.
void validateConfig(const StudySetup& setup, const StudyConfig& config, int width, int height);

/// The scene of a configuration: the vitrector's tip at P + tip_height n pointing away from its
/// trocar, its diameter from the gauge, the lamp (light pipe tip) at lamp_distance from its aim,
/// lamp_angle off the normal there, pointing at it, its cone and source size, the gel's
/// extinction scaled by density.
void applyConfig(const StudySetup& setup, const StudyConfig& config, Scene& scene);

}  // namespace vitreo
