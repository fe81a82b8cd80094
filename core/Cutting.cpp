#include "core/Cutting.h"

#include <algorithm>
#include <cmath>

#include "core/Error.h"

namespace vitreo::core {

namespace {

void checkShape(std::span<const Vec3f> points, float radius, const char* what) {
    for (const Vec3f& p : points) {
        for (const float v : p) {
            if (!std::isfinite(v)) {
                throw ValueError(std::string(what) + ": shape position is not finite");
            }
        }
    }
    if (!(radius >= 0.0f) || !std::isfinite(radius)) {
        throw ValueError(std::string(what) + ": radius must be finite and >= 0, got " +
                         std::to_string(radius));
    }
}

}  // namespace

std::vector<uint32_t> elementsInCapsule(const Lattice& lattice, const Vec3f& a, const Vec3f& b,
                                        float radius) {
    checkShape(std::array<Vec3f, 2>{a, b}, radius, "elementsInCapsule");
    const float ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const float len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    const float r2 = radius * radius;
    // The capsule's bounding box (padded a little against rounding) rejects most elements
    // with three comparisons per axis before the distance is computed.
    float lo[3], hi[3];
    for (int c = 0; c < 3; ++c) {
        const float pad = radius * (1.0f + 1e-5f) + 1e-4f;
        lo[c] = std::min(a[c], b[c]) - pad;
        hi[c] = std::max(a[c], b[c]) + pad;
    }
    const float* x = lattice.positions(0);
    const float* y = lattice.positions(1);
    const float* z = lattice.positions(2);
    std::vector<uint32_t> inside;
    for (size_t e = 0; e < lattice.size(); ++e) {
        if (x[e] < lo[0] || x[e] > hi[0] || y[e] < lo[1] || y[e] > hi[1] || z[e] < lo[2] ||
            z[e] > hi[2]) {
            continue;
        }
        if (lattice.removed(e)) continue;
        const Vec3f p = lattice.position(e);
        const float ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
        float t = len2 > 0 ? (ap[0] * ab[0] + ap[1] * ab[1] + ap[2] * ab[2]) / len2 : 0.0f;
        t = std::clamp(t, 0.0f, 1.0f);
        float d2 = 0;
        for (int c = 0; c < 3; ++c) {
            const float q = ap[c] - t * ab[c];
            d2 += q * q;
        }
        if (d2 <= r2) inside.push_back(static_cast<uint32_t>(e));
    }
    return inside;
}

std::vector<uint32_t> elementsInSphere(const Lattice& lattice, const Vec3f& center, float radius) {
    return elementsInCapsule(lattice, center, center, radius);
}

size_t cutSphere(Lattice& lattice, const Vec3f& center, float radius) {
    return lattice.remove(elementsInSphere(lattice, center, radius));
}

size_t cutCapsule(Lattice& lattice, const Vec3f& a, const Vec3f& b, float radius) {
    return lattice.remove(elementsInCapsule(lattice, a, b, radius));
}

size_t cutElements(Lattice& lattice, std::span<const uint32_t> elements) {
    return lattice.remove(elements);
}

}  // namespace vitreo::core
