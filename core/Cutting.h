// Cutting / carving (Frisken-Gibson's linked volumes): elements inside an instrument's shape
// are removed; their links vanish, the rest stays a valid lattice, and later solves never
// reach them. Shapes are tested against the elements' current (deformed) positions, in index
// space, because an instrument acts on the tissue where it is now.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "core/Lattice.h"
#include "core/Types.h"

namespace vitreo::core {

/// Active elements whose current position lies within `radius` of `center` (inclusive).
std::vector<uint32_t> elementsInSphere(const Lattice& lattice, const Vec3f& center, float radius);
/// Active elements within `radius` of the segment a-b (inclusive).
std::vector<uint32_t> elementsInCapsule(const Lattice& lattice, const Vec3f& a, const Vec3f& b,
                                        float radius);

/// Removes the elements in the shape; returns how many were removed. Throws ValueError
/// (nothing removed) for a non-finite shape or a negative radius.
size_t cutSphere(Lattice& lattice, const Vec3f& center, float radius);
size_t cutCapsule(Lattice& lattice, const Vec3f& a, const Vec3f& b, float radius);
/// Removes the given elements (out of range: ValueError, nothing removed).
size_t cutElements(Lattice& lattice, std::span<const uint32_t> elements);

}  // namespace vitreo::core
