#include "tools/imaging/Srgb.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace vitreo {

double srgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

float linearToSrgb(float c) {
    c = std::clamp(c, 0.0f, 1.0f);
    return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

std::span<const float, 65536> srgbToLinearTable() {
    static const std::array<float, 65536> table = [] {
        std::array<float, 65536> t{};
        for (std::size_t i = 0; i < t.size(); ++i)
            t[i] = static_cast<float>(srgbToLinear(static_cast<double>(i) / 65535.0));
        return t;
    }();
    return table;
}

}  // namespace vitreo
