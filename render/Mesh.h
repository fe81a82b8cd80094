// Triangle meshes with simple materials, placed in the world.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vitreo::render {

namespace impl {
/// A number unique in the process, renewed whenever its owner is constructed, copied, moved
/// (on both sides) or touched: two owners never share one, and an owner's number changes
/// whenever its contents may have.
class Generation {
public:
    Generation() noexcept : mValue(next()) {}
    Generation(const Generation&) noexcept : mValue(next()) {}
    Generation(Generation&& other) noexcept : mValue(next()) { other.renew(); }
    Generation& operator=(const Generation&) noexcept {
        renew();
        return *this;
    }
    Generation& operator=(Generation&& other) noexcept {
        renew();
        other.renew();
        return *this;
    }
    void renew() noexcept { mValue = next(); }
    std::uint64_t value() const noexcept { return mValue; }

private:
    static std::uint64_t next() noexcept;
    std::uint64_t mValue;
};
}  // namespace impl

struct Mesh {
    std::vector<Eigen::Vector3f> positions;  // object space, mm
    std::vector<Eigen::Vector3f> normals;    // per vertex, unit
    std::vector<Eigen::Vector2f> uvs;        // empty or one per vertex
    std::vector<uint32_t> indices;           // triangles

    std::size_t triangleCount() const { return indices.size() / 3; }

    /// The mesh's identity for the renderer's GPU copies (Renderer::setMeshes): new for every
    /// mesh constructed, copied or moved, and after touch().
    std::uint64_t generation() const { return mGeneration.value(); }
    /// Call after changing the vectors of a mesh in place once a renderer has uploaded it, so
    /// that the next setMeshes uploads it again.
    void touch() { mGeneration.renew(); }

private:
    impl::Generation mGeneration;
};

/// Loads OBJ, PLY, STL, glTF, ... through assimp, all parts merged into one mesh (with smooth
/// normals where the file has none). Throws IoError for a file that cannot be read and
/// InputError, with the importer's reason, for one that holds no usable triangle mesh.
Mesh loadMesh(const std::string& path);

/// A UV sphere around the origin; normals point outwards.
Mesh makeSphere(float radiusMm, int segments = 48, int rings = 24);
/// A closed cylinder along +z from z = 0 to z = lengthMm.
Mesh makeCylinder(float radiusMm, float lengthMm, int segments = 32);
/// A square in the z = 0 plane, centred on the origin, normal +z.
Mesh makeQuad(float sizeMm);

/// An 8-bit sRGB RGBA image, rows from the top.
struct TextureImage {
    int width = 0, height = 0;
    std::vector<std::uint8_t> rgba;
};

/// How a material's texture lies on its mesh.
enum class TextureMapping {
    Uv,  ///< through the mesh's uvs
    /// About a pole, for a globe around the object's origin (the fundus): the direction at
    /// angle rho from `poleAxis` and azimuth phi from `poleRight` (towards poleRight x poleAxis,
    /// "up") lies at (cos phi, sin phi) rho / poleMaxAngleRad of the image's half width from
    /// its centre: an azimuthal equidistant map, distances along the sphere kept.
    AboutPole,
};

struct SurfaceMaterial {
    Eigen::Vector3f baseColor{0.8f, 0.8f, 0.8f};  // linear RGB albedo
    /// The normalised Blinn-Phong lobe: ks and its exponent n (shaders/mesh.frag).
    float specular = 0.2f;
    float shininess = 32.0f;
    bool castsShadow = true;
    /// Optional colour texture (sRGB) instead of baseColor (shared, uploaded once per image;
    /// the program decodes image files into it).
    std::shared_ptr<const TextureImage> textureImage;
    TextureMapping mapping = TextureMapping::Uv;
    Eigen::Vector3f poleAxis{0.0f, 0.0f, -1.0f};  // AboutPole, object space
    Eigen::Vector3f poleRight{1.0f, 0.0f, 0.0f};
    float poleMaxAngleRad = 2.5f;
};

/// The orthonormal frame of an AboutPole mapping: the pole, the image's right (poleRight made
/// orthogonal to the pole) and its up (right x pole).
struct PoleFrame {
    Eigen::Vector3f axis, right, up;
};
PoleFrame poleFrame(const SurfaceMaterial& material);

/// The texture coordinates (u right, v up, in [0, 1] inside the image) that the AboutPole
/// mapping gives the object-space point `p`, as shaders/mesh.frag computes them.
Eigen::Vector2f aboutPoleUv(const SurfaceMaterial& material, const Eigen::Vector3f& p);

struct MeshInstance {
    const Mesh* mesh = nullptr;  // read by Renderer::setMeshes only (it draws a GPU copy)
    Eigen::Affine3f worldFromObject = Eigen::Affine3f::Identity();
    SurfaceMaterial material;
    /// The instance's number in label images (Renderer::labels); 0 for none.
    std::uint16_t labelId = 0;
};

}  // namespace vitreo::render
