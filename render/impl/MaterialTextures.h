// The colour textures of mesh materials on the GPU, one per file, loaded on first use.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "render/Mesh.h"
#include "render/impl/GlFunctions.h"

namespace vitreo::render::impl {

class MaterialTextures {
public:
    /// Reads and uploads the texture files of `instances` not loaded yet (sRGB, bottom row
    /// first as GL expects). Throws IoError for a file that cannot be read and InputError for
    /// one that is not an image, naming the file.
    void load(const GlFunctions& gl, const std::vector<MeshInstance>& instances);
    /// The texture of a loaded file.
    GLuint at(const std::string& path) const { return mTextures.at(path); }
    void release(const GlFunctions& gl);

private:
    std::map<std::string, GLuint> mTextures;
};

}  // namespace vitreo::render::impl
