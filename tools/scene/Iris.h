// The iris's texture: radial stroma fibres, the collarette, crypts, the pupil's dark ruff and the
// darker limbal ring, seeded; laid on the iris ring through its uvs (u around, v outwards).
#pragma once

#include <cstdint>

#include "render/Mesh.h"

namespace vitreo {

/// A `width` x `height` sRGB texture: columns around the ring, rows from the outer edge (top)
/// to the pupil's edge (bottom).
render::TextureImage paintIris(std::uint32_t seed, int width, int height);

}  // namespace vitreo
