// `vitreo make-meshes DIR`: generates the instrument meshes the example scenes load through
// assimp (scenes/meshes/*.obj). Run once and committed; re-run after changing the shapes.
//
// Object frame of an instrument mesh: the tip at the origin, the shaft along +z toward the
// handle, millimetres, drawn for a 1 mm outer diameter and a 30 mm shaft. A scene scales x and y
// by its diameter_mm and z by length_mm / 30, so one file serves every gauge.
#include <assimp/scene.h>
#include <assimp/Exporter.hpp>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <vector>

#include "core/Error.h"
#include "tools/commands/Commands.h"
#include "tools/common/Cli.h"

namespace vitreo {

namespace {

struct MeshBuilder {
    std::vector<aiVector3D> positions, normals;
    std::vector<unsigned> indices;

    unsigned vertex(aiVector3D p, aiVector3D n) {
        positions.push_back(p);
        n.Normalize();
        normals.push_back(n);
        return unsigned(positions.size() - 1);
    }
    // A ring-swept surface: profile points (radius, z) revolved around the z axis, with smooth
    // normals from the profile's tangent.
    void lathe(const std::vector<std::pair<float, float>>& profile, int segments) {
        const unsigned base = unsigned(positions.size());
        const int rings = int(profile.size());
        for (int r = 0; r < rings; ++r) {
            const auto prev = profile[std::max(r - 1, 0)],
                       next = profile[std::min(r + 1, rings - 1)];
            const float dr = next.first - prev.first, dz = next.second - prev.second;
            for (int s = 0; s <= segments; ++s) {
                const float a = 2.0f * float(M_PI) * float(s) / float(segments);
                const float c = std::cos(a), sn = std::sin(a);
                // The outward normal is the profile tangent (dr, dz) turned by 90 degrees.
                vertex({profile[r].first * c, profile[r].first * sn, profile[r].second},
                       {dz * c, dz * sn, -dr});
            }
        }
        for (int r = 0; r + 1 < rings; ++r)
            for (int s = 0; s < segments; ++s) {
                const unsigned a = base + unsigned(r * (segments + 1) + s), b = a + 1;
                const unsigned c = a + unsigned(segments + 1), d = c + 1;
                indices.insert(indices.end(), {a, c, b, b, c, d});
            }
    }
};

void exportObj(const MeshBuilder& m, const std::filesystem::path& file, const char* name) {
    aiScene scene;
    scene.mRootNode = new aiNode();
    scene.mRootNode->mName = name;
    scene.mMaterials = new aiMaterial* [1] { new aiMaterial() };
    scene.mNumMaterials = 1;
    scene.mMeshes = new aiMesh* [1] { new aiMesh() };
    scene.mNumMeshes = 1;
    scene.mRootNode->mMeshes = new unsigned[1]{0};
    scene.mRootNode->mNumMeshes = 1;
    aiMesh* mesh = scene.mMeshes[0];
    mesh->mName = name;
    mesh->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    mesh->mNumVertices = unsigned(m.positions.size());
    mesh->mVertices = new aiVector3D[mesh->mNumVertices];
    mesh->mNormals = new aiVector3D[mesh->mNumVertices];
    std::copy(m.positions.begin(), m.positions.end(), mesh->mVertices);
    std::copy(m.normals.begin(), m.normals.end(), mesh->mNormals);
    mesh->mNumFaces = unsigned(m.indices.size() / 3);
    mesh->mFaces = new aiFace[mesh->mNumFaces];
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        mesh->mFaces[f].mNumIndices = 3;
        mesh->mFaces[f].mIndices =
            new unsigned[3]{m.indices[3 * f], m.indices[3 * f + 1], m.indices[3 * f + 2]};
    }
    const std::filesystem::path tmp = file.string() + ".tmp";
    Assimp::Exporter exporter;
    if (exporter.Export(&scene, "objnomtl", tmp.string()) != AI_SUCCESS)
        throw IoError(file.string() + ": cannot write mesh: " + exporter.GetErrorString());
    std::filesystem::rename(tmp, file);
}

// 1 mm diameter, 30 mm shaft. The vitrector's tip is closed and slightly rounded (its port is
// a side opening 0.3 mm behind the tip); the light pipe ends in a flat polished fibre face.
MeshBuilder vitrector() {
    MeshBuilder m;
    std::vector<std::pair<float, float>> profile{{0.0f, 0.0f}, {0.3f, 0.02f}, {0.45f, 0.08f},
                                                 {0.5f, 0.2f}, {0.5f, 30.0f}, {0.0f, 30.0f}};
    m.lathe(profile, 32);
    return m;
}

MeshBuilder lightPipe() {
    MeshBuilder m;
    std::vector<std::pair<float, float>> profile{
        {0.0f, 0.0f}, {0.49f, 0.0f}, {0.5f, 0.01f}, {0.5f, 30.0f}, {0.0f, 30.0f}};
    m.lathe(profile, 32);
    return m;
}

}  // namespace

int runMakeMeshes(const Args& args) {
    ArgParser p("vitreo make-meshes",
                "Generate the instrument meshes (OBJ, through assimp) that the example scenes "
                "load:\nvitrector.obj and light_pipe.obj, tip at the origin, shaft along +z, 1 mm "
                "diameter, 30 mm long.");
    p.positional("DIR", "output folder (e.g. scenes/meshes)");
    if (!p.parse(args)) return 0;
    const std::filesystem::path dir = p.get("DIR");
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw IoError(dir.string() + ": cannot create folder: " + ec.message());
    exportObj(vitrector(), dir / "vitrector.obj", "vitrector");
    exportObj(lightPipe(), dir / "light_pipe.obj", "light_pipe");
    std::cout << "wrote " << (dir / "vitrector.obj").string() << " and "
              << (dir / "light_pipe.obj").string() << "\n";
    return 0;
}

}  // namespace vitreo
