#include "tools/scene/Iris.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tools/imaging/Srgb.h"

namespace vitreo {

namespace {

double hash(std::int64_t x, std::int64_t y, std::uint32_t seed) {
    std::uint64_t h = std::uint64_t(x) * 0x9E3779B97F4A7C15ull ^
                      std::uint64_t(y) * 0xC2B2AE3D27D4EB4Full ^
                      std::uint64_t(seed) * 0x165667B19E3779F9ull;
    h ^= h >> 29;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 32;
    return double(h >> 11) * 0x1.0p-53;
}

// Value noise, periodic in x with period `px` cells (around the ring).
double noise(double x, double y, int px, std::uint32_t seed) {
    const double fx = std::floor(x), fy = std::floor(y);
    const std::int64_t ix = std::int64_t(fx), iy = std::int64_t(fy);
    auto cell = [&](std::int64_t i, std::int64_t j) { return hash(((i % px) + px) % px, j, seed); };
    const double tx = (x - fx) * (x - fx) * (3 - 2 * (x - fx));
    const double ty = (y - fy) * (y - fy) * (3 - 2 * (y - fy));
    const double a = cell(ix, iy), b = cell(ix + 1, iy), c = cell(ix, iy + 1),
                 d = cell(ix + 1, iy + 1);
    return a + (b - a) * tx + (c - a) * ty + (a - b - c + d) * tx * ty;
}

}  // namespace

render::TextureImage paintIris(std::uint32_t seed, int width, int height) {
    render::TextureImage img;
    img.width = width;
    img.height = height;
    img.rgba.assign(std::size_t(width) * std::size_t(height) * 4, 255);
    const double stroma[3] = {0.11, 0.06, 0.028}, light[3] = {0.20, 0.12, 0.06};
    for (int j = 0; j < height; ++j) {
        const double r = 1.0 - (j + 0.5) / height;  // 0 at the pupil, 1 at the outer edge
        for (int i = 0; i < width; ++i) {
            const double u = (i + 0.5) / width;
            // Radial fibres: noise stretched along the radius, many cells around the ring.
            const double fibres = 0.6 * noise(u * 180, r * 2.0, 180, seed) +
                                  0.4 * noise(u * 360, r * 4.0, 360, seed + 1);
            // The collarette, a paler wavy ring about a third of the way out; crypts outside it.
            const double collar = 0.33 + 0.03 * std::sin(2 * std::numbers::pi * u * 23 +
                                                         3 * noise(u * 40, 0, 40, seed + 2));
            const double ring = std::exp(-std::pow((r - collar) / 0.035, 2));
            const double crypt = std::max(0.0, noise(u * 60, r * 6, 60, seed + 3) - 0.7) / 0.3;
            double shade =
                0.75 + 0.5 * fibres + 0.5 * ring - 0.6 * crypt * (r > collar ? 1.0 : 0.0);
            // The pupil's dark ruff and the darker rim at the limbus.
            shade *= 1.0 - 0.85 * std::exp(-r / 0.025) -
                     0.4 * std::pow(std::max(0.0, r - 0.85) / 0.15, 2);
            const std::size_t at = (std::size_t(j) * std::size_t(width) + std::size_t(i)) * 4;
            for (int k = 0; k < 3; ++k) {
                const double c = stroma[k] + ring * (light[k] - stroma[k]);
                img.rgba[at + std::size_t(k)] =
                    std::uint8_t(std::lround(255.0f * linearToSrgb(float(c * shade))));
            }
        }
    }
    return img;
}

}  // namespace vitreo
