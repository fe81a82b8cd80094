// LDR-FLIP, the perceptual difference of Andersson, Nilsson, Akenine-Moeller, Oskarsson, Astroem
// and Fairchild 2020, "FLIP: A Difference Evaluator for Alternating Images", Proc. ACM CGIT 3(2)
// (HPG 2020).
#pragma once

#include <vector>

#include "tools/imaging/NormalisedImage.h"

namespace vitreo::diff {

/// Viewing conditions for FLIP: pixels per degree of visual angle. The default is FLIP's
/// standard observer: a 0.7 m wide 3840-pixel monitor seen from 0.7 m, about 67 px/degree.
struct FlipViewing {
    double pixelsPerDegree = 0.7 * (3840.0 / 0.7) * 3.14159265358979323846 / 180.0;
};

/// The per-pixel LDR-FLIP error map (width*height values in [0, 1]) of the colour channels
/// (sRGB-encoded). Gray images are compared as gray RGB. Throws ValueError when the shapes
/// differ.
std::vector<float> flipErrorMap(const Image& ref, const Image& test,
                                const FlipViewing& viewing = {});

}  // namespace vitreo::diff
