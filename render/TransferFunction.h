// Density -> optical properties of the gel (Beer-Lambert: transmittance = exp(-sigma_t * L)).
#pragma once

#include <Eigen/Core>

namespace vitreo::render {

/// Linear in density: sigma_a = density * absorption, sigma_s = density * scattering (per mm,
/// RGB); extinction sigma_t = sigma_a + sigma_s, single-scattering albedo sigma_s / sigma_t.
/// vdb_render's -absorb/-scatter are per voxel: divide them by the voxel size in mm.
struct TransferFunction {
    Eigen::Vector3f absorption{0.05f, 0.05f, 0.05f};  // per mm per unit density
    Eigen::Vector3f scattering{0.1f, 0.1f, 0.1f};     // per mm per unit density
    /// Densities below this are treated as empty (like vdb_render's -cutoff).
    float densityCutoff = 0.005f;
    /// Henyey-Greenstein anisotropy in [-0.95, 0.95]; 0 scatters evenly. The phase function is
    /// normalised over the sphere (1 / 4 pi at g = 0). Forward scattering (> 0) makes the gel
    /// glow where the camera looks towards the lamp, and little elsewhere.
    float anisotropy = 0.0f;
    /// vdb_render's convention instead: the phase function 4 pi times larger (1 at g = 0), so
    /// that the same -light values give vdb_render's images.
    bool vdbRenderPhase = false;
    /// Multiple scattering, approximated by the similarity relation (van de Hulst 1980;
    /// the delta-Eddington idea of Joseph, Wiscombe and Weinman 1976): of the light scattered
    /// forward-peaked, a share g goes on along its path as if unscattered, so camera and light
    /// rays are attenuated by sigma_a + (1 - g) sigma_s instead of sigma_t, while the single
    /// scattering towards the camera stays sigma_s p. Off: single scattering only.
    bool similarityTransport = false;
    /// Gradient-based highlights where the lamp reflects off gel surfaces (Blinn-Phong on the
    /// density gradient); 0 turns them off.
    float specular = 0.0f;
    float shininess = 40.0f;
    /// Density change per voxel at which a sample counts fully as a surface.
    float gradientForFullSurface = 0.2f;
    /// Along the lamp's shadow rays, attenuation divided by (1 + gain * distance in voxels),
    /// imitating multiple scattering (vdb_render's -gain); 0 is plain Beer-Lambert.
    float shadowGain = 0.0f;
};

}  // namespace vitreo::render
