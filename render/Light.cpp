#include "render/Light.h"

#include <cmath>
#include <numbers>

namespace vitreo::render {

float cosineLobeExponent(float fullAngleDeg) {
    const float half = 0.5f * fullAngleDeg * std::numbers::pi_v<float> / 180.0f;
    return std::log(0.1f) / std::log(std::cos(half));
}

}  // namespace vitreo::render
