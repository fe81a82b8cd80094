// The meshes on the GPU (a vertex array and its buffers each), keyed by Mesh::generation(),
// so a mesh is uploaded once however many instances draw it, and a different mesh is never
// mistaken for it, even one built at the same address.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <map>
#include <vector>

#include "render/Mesh.h"
#include "render/impl/GlFunctions.h"

namespace vitreo::render::impl {

struct GpuMesh {
    GLuint vao = 0, buffers[4] = {0, 0, 0, 0};  // positions, normals, uvs, indices
    GLsizei indexCount = 0;
    Eigen::AlignedBox3f bounds;    // object space
    std::uint64_t generation = 0;  // the Mesh's (Mesh::generation)
};

class GpuMeshCache {
public:
    /// Uploads the meshes of `instances` that are not on the GPU yet and frees those that
    /// `instances` no longer uses. Returns the GPU mesh of each instance, valid until the next
    /// update. The instances must be valid (checked by Renderer::setMeshes).
    std::vector<const GpuMesh*> update(const GlFunctions& gl,
                                       const std::vector<MeshInstance>& instances);
    void release(const GlFunctions& gl);

private:
    std::map<std::uint64_t, GpuMesh> mMeshes;
};

}  // namespace vitreo::render::impl
