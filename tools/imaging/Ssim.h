// SSIM, the structural similarity index of Wang, Bovik, Sheikh and Simoncelli 2004, "Image
// quality assessment: from error visibility to structural similarity", IEEE TIP 13(4).
#pragma once

#include "tools/imaging/NormalisedImage.h"

namespace vitreo::diff {

/// Mean SSIM of one channel pair (planes of width*height values in [0, 1]): Gaussian window
/// 11x11, sigma 1.5, K1 = 0.01, K2 = 0.03, L = 1 (the 8-bit definition with values / 255),
/// averaged over the valid region (no padding), as Wang et al.'s reference implementation.
double ssimPlane(const float* a, const float* b, int width, int height);
/// Mean SSIM over the colour channels of two images of the same shape (alpha ignored).
/// Throws ValueError when the shapes differ.
double ssim(const Image& a, const Image& b);

}  // namespace vitreo::diff
