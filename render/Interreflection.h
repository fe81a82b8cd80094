// Light interreflected inside a sphere with a diffuse wall: the globe, lined by the retina.
//
// Between two points of one sphere the configuration factor is dA / (4 pi R^2), wherever the
// two points lie (the integrating sphere's property: Goebel, "Generalized integrating-sphere
// theory", Applied Optics 6(1), 1967). So the light a Lambertian wall reflects once reaches
// every point of the wall with the same irradiance, <rho E0> (the mean over the sphere's area of
// the albedo times the direct irradiance), and every further bounce multiplies it by <rho>:
//
//     E_ind = <rho E0> / (1 - <rho>),
//
// with rho = 0 where the sphere is open (the light leaves). Inside, the wall's mean radiance is
// E_ind / pi, which the renderer applies from every direction alike to the meshes and the gel.
// Left out: the wall's departure from Lambert (its small specular lobe), the light the
// instruments reflect, and the gel's scattering of the exchanged light beyond a mean attenuation.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "render/Light.h"
#include "render/Mesh.h"

namespace vitreo::render {

/// The wall as equal-area patches over the whole sphere (a Fibonacci lattice).
struct SphericalEnclosure {
    Eigen::Vector3f centre{0.0f, 0.0f, 0.0f};
    float radiusMm = 1.0f;
    std::vector<Eigen::Vector3f> directions;  // unit, from the centre to each patch
    std::vector<Eigen::Vector3f> albedo;      // linear RGB of each patch; 0 where open
    /// The attenuation per mm of the medium filling it (the gel's extinction, reduced by its
    /// forward scattering), applied along the lamp's light to the wall and along the mean
    /// chord 4R/3 between wall points.
    Eigen::Vector3f extinctionPerMm{0.0f, 0.0f, 0.0f};
};

/// `patches` equal-area patches of the sphere, each with the albedo `albedoTowards` gives for
/// its direction from the centre.
SphericalEnclosure makeSphericalEnclosure(
    const Eigen::Vector3f& centre, float radiusMm, int patches,
    const std::function<Eigen::Vector3f(const Eigen::Vector3f& direction)>& albedoTowards);

/// E_ind for the spots' light (their direct light stopped by the instances of `occluders` that
/// cast shadows). Deterministic; costs patches x spots rays against the occluders' triangles.
Eigen::Vector3f interreflectedIrradiance(const SphericalEnclosure& enclosure,
                                         const std::vector<SpotLight>& spots,
                                         const std::vector<MeshInstance>& occluders);

}  // namespace vitreo::render
