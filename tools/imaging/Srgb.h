// The sRGB transfer function (IEC 61966-2-1), once for the tools: decoding for the image metrics
// and studies, encoding for the image writer.
#pragma once

#include <cstdint>
#include <span>

namespace vitreo {

/// An sRGB-encoded value in [0, 1] to linear light.
double srgbToLinear(double encoded);

/// Linear light to an sRGB-encoded value in [0, 1], clamped first. Single precision, as the
/// image writer quantises it (tools/imaging/ImageFile.h).
float linearToSrgb(float linear);

/// srgbToLinear(k / 65535) for every 16-bit code k, as float. Exact for 8-bit codes too: v / 255
/// is the same double as 257 v / 65535.
std::span<const float, 65536> srgbToLinearTable();

/// srgbToLinear(v / 255) as float, from the table.
inline float srgb8ToLinear(std::uint8_t v) {
    return srgbToLinearTable()[v * 257u];
}

}  // namespace vitreo
