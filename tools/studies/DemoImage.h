// The demonstration image of `vitreo deform2d` (scenes/images/hair_demo.png at 200x200).
#pragma once

#include <opencv2/core.hpp>

namespace vitreo {

/// A rigid structure in soft surroundings, like the hair at the left border of the seed paper's
/// Fig. 6 (Schill et al. 1999): five black strands near the left edge, a half-stiff gray
/// inclusion, on a light soft background with a faint grid that shows the deformation. CV_8UC1;
/// the drawing scales with the size.
cv::Mat makeDemoImage(int width, int height);

}  // namespace vitreo
