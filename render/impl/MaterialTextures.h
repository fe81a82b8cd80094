// The colour textures of mesh materials on the GPU, one per image, uploaded on first use.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "render/Mesh.h"
#include "render/impl/GlFunctions.h"

namespace vitreo::render::impl {

class MaterialTextures {
public:
    /// Uploads the texture images of `instances` not loaded yet (sRGB, bottom row first as GL
    /// expects) and frees those they no longer use. Throws InputError for an image whose size
    /// does not match its pixels.
    void load(const GlFunctions& gl, const std::vector<MeshInstance>& instances);
    /// The texture of a loaded material (0: none).
    GLuint of(const SurfaceMaterial& m) const;
    void release(const GlFunctions& gl);

private:
    // Images by identity; the shared pointers keep them alive while their textures are.
    std::map<const TextureImage*, std::pair<std::shared_ptr<const TextureImage>, GLuint>> mImages;
};

}  // namespace vitreo::render::impl
