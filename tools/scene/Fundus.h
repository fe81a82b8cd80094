// The procedural fundus: the retina's anatomy from published figures (scenes/README.md), seeded,
// and painted as a texture in the projection the renderer lays about the posterior pole.
//
// Positions are on the retina, in mm along its surface from the fovea: X nasal, Y superior
// (an azimuthal equidistant map about the posterior pole, render::TextureMapping).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "render/Mesh.h"

namespace vitreo {

struct FundusSpec {
    std::uint32_t seed = 1;       // the vessels' branching and the choroid's pattern
    double pigmentation = 0.5;    // 0 pale (thin pigment) .. 1 dark
    double choroidTexture = 0.5;  // strength of the tigroid pattern, 0 .. 1
};

/// A vessel: a polyline from where it leaves its parent (or the disc) with its diameter there.
struct FundusVessel {
    bool artery = false;
    int depth = 0;  // 0: one of the main branches leaving the disc
    std::vector<Eigen::Vector2d> pointsMm;
    std::vector<double> diametersMm;  // per point
};

struct FundusAnatomy {
    Eigen::Vector2d discMm{0, 0};       // the optic disc's centre
    Eigen::Vector2d discRadiiMm{0, 0};  // horizontal, vertical
    double cupToDisc = 0;
    double maculaDiameterMm = 0, foveaDiameterMm = 0, foveolaDiameterMm = 0;
    double avascularRadiusMm = 0;  // no vessel enters this disc about the fovea
    std::vector<FundusVessel> vessels;
};

/// The anatomy for `spec`: the disc 4.25 mm nasal of the fovea and 0.65 mm above it, four main
/// arteries and veins leaving it (the temporal ones arching around the macula), branching
/// dichotomously with Murray's law (d^3 = d1^3 + d2^3). The same spec gives the same anatomy.
FundusAnatomy makeFundusAnatomy(const FundusSpec& spec);

/// The anatomy painted into a `size` x `size` sRGB texture whose half width spans
/// `maxAngleRad` of the retina sphere of `retinaRadiusMm` from the posterior pole.
render::TextureImage paintFundus(const FundusAnatomy& anatomy, const FundusSpec& spec,
                                 double retinaRadiusMm, double maxAngleRad, int size);

}  // namespace vitreo
