// Uploading meshes into vertex arrays, and freeing those no instance draws any more.
#include "render/impl/GpuMeshCache.h"

#include <set>

namespace vitreo::render::impl {

namespace {

GpuMesh upload(const GlFunctions& gl, const Mesh& m) {
    GpuMesh g;
    gl.GenVertexArrays(1, &g.vao);
    gl.BindVertexArray(g.vao);
    gl.GenBuffers(4, g.buffers);
    std::vector<Eigen::Vector2f> uvs = m.uvs;
    if (uvs.empty()) uvs.assign(m.positions.size(), Eigen::Vector2f::Zero());
    auto attribute = [&](int slot, int attrib, const void* data, std::size_t bytes, int comps) {
        gl.BindBuffer(GL_ARRAY_BUFFER, g.buffers[slot]);
        gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(bytes), data, GL_STATIC_DRAW);
        gl.VertexAttribPointer(attrib, comps, GL_FLOAT, GL_FALSE, 0, nullptr);
        gl.EnableVertexAttribArray(attrib);
    };
    attribute(0, 0, m.positions.data(), m.positions.size() * sizeof(Eigen::Vector3f), 3);
    attribute(1, 1, m.normals.data(), m.normals.size() * sizeof(Eigen::Vector3f), 3);
    attribute(2, 2, uvs.data(), uvs.size() * sizeof(Eigen::Vector2f), 2);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.buffers[3]);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(uint32_t)),
                  m.indices.data(), GL_STATIC_DRAW);
    g.indexCount = static_cast<GLsizei>(m.indices.size());
    for (const Eigen::Vector3f& p : m.positions) g.bounds.extend(p);
    g.generation = m.generation();
    gl.BindVertexArray(0);
    return g;
}

void destroy(const GlFunctions& gl, GpuMesh& g) {
    gl.DeleteVertexArrays(1, &g.vao);
    gl.DeleteBuffers(4, g.buffers);
}

}  // namespace

std::vector<const GpuMesh*> GpuMeshCache::update(const GlFunctions& gl,
                                                 const std::vector<MeshInstance>& instances) {
    std::vector<const GpuMesh*> out;
    std::set<std::uint64_t> used;
    for (const MeshInstance& inst : instances) {
        const std::uint64_t key = inst.mesh->generation();
        auto it = mMeshes.find(key);
        if (it == mMeshes.end()) it = mMeshes.emplace(key, upload(gl, *inst.mesh)).first;
        out.push_back(&it->second);
        used.insert(key);
    }
    for (auto it = mMeshes.begin(); it != mMeshes.end();) {
        if (used.count(it->first)) {
            ++it;
        } else {
            destroy(gl, it->second);
            it = mMeshes.erase(it);
        }
    }
    return out;
}

void GpuMeshCache::release(const GlFunctions& gl) {
    for (auto& [key, g] : mMeshes) destroy(gl, g);
    mMeshes.clear();
}

}  // namespace vitreo::render::impl
