// Mesh identity, mesh loading through assimp, and the primitive meshes of the default scene
// and the tests.
#include "render/Mesh.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <new>
#include <numbers>

#include "render/Error.h"

namespace vitreo::render {

std::uint64_t impl::Generation::next() noexcept {
    static std::atomic<std::uint64_t> counter{0};
    return counter.fetch_add(1, std::memory_order_relaxed) + 1;
}

namespace {

// The file through assimp (all parts pre-transformed into one space, triangulated, smooth
// normals where it has none); assimp's failures become InputError with its reason.
const aiScene* importScene(Assimp::Importer& importer, const std::string& path) {
    const aiScene* scene = nullptr;
    try {
        scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                            aiProcess_GenSmoothNormals |
                                            aiProcess_PreTransformVertices | aiProcess_SortByPType);
    } catch (const std::bad_alloc&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(path + ": cannot read the mesh (" + e.what() + ")");
    }
    if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) || scene->mNumMeshes == 0) {
        const std::string why = importer.GetErrorString();
        throw InputError(path + (why.empty() ? std::string(": not a mesh (assimp found none in it)")
                                             : ": cannot read the mesh (" + why + ")"));
    }
    return scene;
}

// Appends the triangles of one part (the importer's vertices, normals and, when every part has
// them, uvs).
void appendPart(Mesh& out, const aiMesh& part, bool withUvs) {
    const auto base = static_cast<uint32_t>(out.positions.size());
    for (unsigned v = 0; v < part.mNumVertices; ++v) {
        const aiVector3D& p = part.mVertices[v];
        out.positions.emplace_back(p.x, p.y, p.z);
        const aiVector3D n = part.HasNormals() ? part.mNormals[v] : aiVector3D(0, 0, 1);
        out.normals.emplace_back(Eigen::Vector3f(n.x, n.y, n.z).normalized());
        if (withUvs) out.uvs.emplace_back(part.mTextureCoords[0][v].x, part.mTextureCoords[0][v].y);
    }
    for (unsigned f = 0; f < part.mNumFaces; ++f) {
        const aiFace& face = part.mFaces[f];
        if (face.mNumIndices != 3) continue;
        for (int k = 0; k < 3; ++k) out.indices.push_back(base + face.mIndices[k]);
    }
}

}  // namespace

Mesh loadMesh(const std::string& path) {
    if (!std::filesystem::exists(path)) throw IoError(path + ": no such mesh file");
    if (!std::ifstream(path, std::ios::binary)) throw IoError(path + ": cannot open the mesh file");
    Assimp::Importer importer;
    const aiScene* scene = importScene(importer, path);
    bool allUvs = true;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
        allUvs = allUvs && scene->mMeshes[m]->HasTextureCoords(0);
    Mesh out;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
        if (scene->mMeshes[m]->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)
            appendPart(out, *scene->mMeshes[m], allUvs);
    if (out.indices.empty()) throw InputError(path + ": the mesh has no triangles");
    for (const Eigen::Vector3f& p : out.positions)
        if (!p.allFinite()) throw InputError(path + ": the mesh has non-finite vertices");
    return out;
}

Mesh makeSphere(float radiusMm, int segments, int rings) {
    segments = std::max(segments, 3);
    rings = std::max(rings, 2);
    Mesh m;
    const float pi = std::numbers::pi_v<float>;
    for (int r = 0; r <= rings; ++r) {
        const float theta = pi * float(r) / float(rings);
        for (int s = 0; s <= segments; ++s) {
            const float phi = 2.0f * pi * float(s) / float(segments);
            const Eigen::Vector3f n(std::sin(theta) * std::cos(phi),
                                    std::sin(theta) * std::sin(phi), std::cos(theta));
            m.positions.push_back(radiusMm * n);
            m.normals.push_back(n);
            m.uvs.emplace_back(float(s) / float(segments), float(r) / float(rings));
        }
    }
    const int row = segments + 1;
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const uint32_t a = r * row + s, b = a + row;
            m.indices.insert(m.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    return m;
}

Mesh makeCylinder(float radiusMm, float lengthMm, int segments) {
    segments = std::max(segments, 3);
    Mesh m;
    const float pi = std::numbers::pi_v<float>;
    // Side: two rings with outward normals.
    for (int s = 0; s <= segments; ++s) {
        const float phi = 2.0f * pi * float(s) / float(segments);
        const Eigen::Vector3f n(std::cos(phi), std::sin(phi), 0.0f);
        for (float z : {0.0f, lengthMm}) {
            m.positions.push_back(radiusMm * n + Eigen::Vector3f(0, 0, z));
            m.normals.push_back(n);
            m.uvs.emplace_back(float(s) / float(segments), z / lengthMm);
        }
    }
    for (int s = 0; s < segments; ++s) {
        const uint32_t a = 2 * s;
        m.indices.insert(m.indices.end(), {a, a + 2, a + 1, a + 1, a + 2, a + 3});
    }
    // Caps: a centre vertex and a ring each.
    for (float z : {0.0f, lengthMm}) {
        const Eigen::Vector3f n(0, 0, z == 0.0f ? -1.0f : 1.0f);
        const auto centre = static_cast<uint32_t>(m.positions.size());
        m.positions.emplace_back(0, 0, z);
        m.normals.push_back(n);
        m.uvs.emplace_back(0.5f, 0.5f);
        for (int s = 0; s <= segments; ++s) {
            const float phi = 2.0f * pi * float(s) / float(segments);
            m.positions.emplace_back(radiusMm * std::cos(phi), radiusMm * std::sin(phi), z);
            m.normals.push_back(n);
            m.uvs.emplace_back(0.5f + 0.5f * std::cos(phi), 0.5f + 0.5f * std::sin(phi));
        }
        for (int s = 0; s < segments; ++s)
            m.indices.insert(m.indices.end(), {centre, centre + 1 + s, centre + 2 + s});
    }
    return m;
}

PoleFrame poleFrame(const SurfaceMaterial& m) {
    const Eigen::Vector3f axis = m.poleAxis.normalized();
    const Eigen::Vector3f right = (m.poleRight - axis * axis.dot(m.poleRight)).normalized();
    return {axis, right, right.cross(axis)};
}

Eigen::Vector2f aboutPoleUv(const SurfaceMaterial& m, const Eigen::Vector3f& p) {
    const PoleFrame f = poleFrame(m);
    const Eigen::Vector3f n = p.normalized();
    const float rho = std::acos(std::clamp(n.dot(f.axis), -1.0f, 1.0f));
    const Eigen::Vector2f t(n.dot(f.right), n.dot(f.up));
    const float len = t.norm();
    const Eigen::Vector2f dir = len > 1e-7f ? Eigen::Vector2f(t / len) : Eigen::Vector2f::Zero();
    return Eigen::Vector2f::Constant(0.5f) + 0.5f * (rho / m.poleMaxAngleRad) * dir;
}

Mesh makeQuad(float sizeMm) {
    Mesh m;
    const float h = 0.5f * sizeMm;
    m.positions = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    m.normals.assign(4, Eigen::Vector3f(0, 0, 1));
    m.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    m.indices = {0, 1, 2, 0, 2, 3};
    return m;
}

}  // namespace vitreo::render
