// Bad input gives a clear error (or, for an empty grid, the meshes alone).
#include <filesystem>
#include <fstream>
#include <optional>
#include <type_traits>
#include <utility>
#include <vector>

#include "render/Error.h"
#include "render/impl/ShaderProgram.h"
#include "tests/render/RenderTestUtil.h"

// assimp's STL importer leaks a few objects when it rejects a corrupt file (the error paths
// tested here); tests/lsan.supp covers Mesa, this is for this suite.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libassimp\n";
}

namespace vitreo::render {
namespace {

void writeFile(const std::string& path, const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
}

template <typename F>
std::string errorOf(F&& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "";
}

TEST(BadInput, EmptyGridRendersTheMeshesAlone) {
    RenderSettings rs;
    rs.width = 64;
    rs.height = 48;
    Renderer r(test::sharedContext(), rs);
    const Mesh quad = makeQuad(10.0f);
    MeshInstance inst;
    inst.mesh = &quad;
    r.setMeshes({inst});
    Lights lights;
    SpotLight lamp;
    lamp.position = {0, 0, 8};
    lights.spots.push_back(lamp);
    const Camera cam = Camera::lookAt({0, 0, 12}, {0, 0, 0}, {0, 1, 0}, 40.0f);
    const Image alone = r.render(cam, lights);
    const VolumeData empty;
    r.setVolume(&empty);
    const Image withEmpty = r.render(cam, lights);
    ASSERT_EQ(alone.size(), withEmpty.size());
    EXPECT_EQ(cv::norm(alone, withEmpty, cv::NORM_INF), 0.0);
    EXPECT_GT(alone.at<cv::Vec4b>(24, 32)[0], 0);  // the quad is lit
}

TEST(BadInput, MissingOrCorruptMeshNamesTheFile) {
    const std::string missing = test::outputPath("no-such-mesh.obj");
    EXPECT_THROW(loadMesh(missing), IoError);
    EXPECT_NE(errorOf([&] { loadMesh(missing); }).find(missing), std::string::npos);
    const std::string corrupt = test::outputPath("corrupt.stl");
    writeFile(corrupt, "solid broken\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n");
    EXPECT_THROW(loadMesh(corrupt), InputError);
    EXPECT_NE(errorOf([&] { loadMesh(corrupt); }).find(corrupt), std::string::npos);
}

// assimp reads a text file named .obj as an OBJ without meshes and gives no error message of
// its own; the error still says what is wrong.
TEST(BadInput, TextFileAsMeshSaysWhy) {
    for (const char* name : {"notes.obj", "notes.txt", "notes.ply"}) {
        const std::string path = test::outputPath(name);
        writeFile(path, "just some notes, not a mesh\n");
        EXPECT_THROW(loadMesh(path), InputError) << name;
        const std::string msg = errorOf([&] { loadMesh(path); });
        EXPECT_NE(msg.find(path), std::string::npos) << msg;
        EXPECT_EQ(msg.find("()"), std::string::npos) << msg;
    }
}

std::vector<MeshInstance> quadWithTexture(const Mesh& quad,
                                          std::shared_ptr<const TextureImage> image) {
    std::vector<MeshInstance> out(1);
    out[0].mesh = &quad;
    out[0].material.baseColor = {0.1f, 0.9f, 0.1f};
    out[0].material.textureImage = std::move(image);
    return out;
}

// The renderer takes textures as pixels (files are decoded by the program): one whose size
// does not match its pixels is refused, and the meshes already set stay.
TEST(BadInput, TextureOfTheWrongSizeIsRefusedAndKeepsTheMeshes) {
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Renderer r(test::sharedContext(), rs);
    const Mesh quad = makeQuad(10.0f);
    r.setMeshes(quadWithTexture(quad, nullptr));
    Lights lights;
    lights.ambient.intensity = 1.0f;
    const Camera cam = Camera::lookAt({0, 0, 12}, {0, 0, 0}, {0, 1, 0}, 40.0f);
    const Image before = r.render(cam, lights);
    auto shortOfPixels = std::make_shared<TextureImage>();
    shortOfPixels->width = 4;
    shortOfPixels->height = 4;
    shortOfPixels->rgba.assign(4 * 4 * 4 - 1, 255);
    EXPECT_THROW(r.setMeshes(quadWithTexture(quad, shortOfPixels)), InputError);
    EXPECT_NE(errorOf([&] { r.setMeshes(quadWithTexture(quad, shortOfPixels)); }).find("size"),
              std::string::npos);
    EXPECT_EQ(cv::norm(before, r.render(cam, lights), cv::NORM_INF), 0.0);
}

TEST(BadInput, ZeroSizeImage) {
    RenderSettings rs;
    rs.width = 0;
    rs.height = 48;
    EXPECT_THROW(Renderer(test::sharedContext(), rs), ValueError);
    rs.width = 64;
    rs.height = 0;
    EXPECT_NE(errorOf([&] { Renderer(test::sharedContext(), rs); }).find("64x0"),
              std::string::npos);
}

TEST(BadInput, AreaLightSamplesOutOfRange) {
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    rs.areaLightSamples = 65;
    EXPECT_NE(errorOf([&] { Renderer(test::sharedContext(), rs); }).find("area light samples"),
              std::string::npos);
    rs.areaLightSamples = -1;
    EXPECT_THROW(Renderer(test::sharedContext(), rs), ValueError);
}

TEST(BadInput, NanInALight) {
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Renderer r(test::sharedContext(), rs);
    const Camera cam = Camera::lookAt({0, 0, 12}, {0, 0, 0}, {0, 1, 0}, 40.0f);
    Lights lights;
    SpotLight lamp;
    lamp.position = {0, std::nanf(""), 8};
    lights.spots.push_back(lamp);
    EXPECT_THROW(r.render(cam, lights), ValueError);
    EXPECT_NE(errorOf([&] { r.render(cam, lights); }).find("NaN"), std::string::npos);
    lights.spots.clear();
    DirectionalLight sun;
    sun.colour.x() = std::numeric_limits<float>::infinity();
    lights.directionals.push_back(sun);
    EXPECT_THROW(r.render(cam, lights), ValueError);
}

TEST(BadInput, DegenerateCamera) {
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Renderer r(test::sharedContext(), rs);
    EXPECT_THROW(r.render(Camera::lookAt({0, 0, 1}, {0, 0, 1}, {0, 1, 0}, 40.0f), Lights{}),
                 ValueError);
    EXPECT_THROW(r.render(Camera::lookAt({0, 0, 1}, {0, 0, 0}, {0, 0, 1}, 40.0f), Lights{}),
                 ValueError);
}

TEST(BadInput, ShaderCompileErrorNamesTheFileWithTheDriverLog) {
    const GlContext& ctx = test::sharedContext();
    const std::string msg = errorOf([&] {
        impl::ShaderProgram p(ctx.gl(), {{GL_FRAGMENT_SHADER, "shaders/broken.frag",
                                          "#version 450 core\nvoid main() { undefinedThing; }\n"}});
    });
    EXPECT_NE(msg.find("shaders/broken.frag"), std::string::npos) << msg;
    EXPECT_NE(msg.find("undefinedThing"), std::string::npos) << msg;
    EXPECT_THROW(impl::ShaderProgram(ctx.gl(), {{GL_FRAGMENT_SHADER, "x.frag", "nonsense"}}),
                 GlError);
    static_assert(std::is_base_of_v<Error, GlError>, "GlError belongs to the error family");
    const std::vector<std::pair<GLenum, std::string>> missing{{GL_VERTEX_SHADER, "no-such.vert"}};
    EXPECT_THROW(impl::ShaderProgram(ctx.gl(), missing), GlError);
}

TEST(BadInput, UnknownBackendName) {
    EXPECT_EQ(parseGlBackend("osmesa"), GlBackend::OSMesa);
    EXPECT_EQ(parseGlBackend("egl"), GlBackend::EGL);
    EXPECT_THROW(parseGlBackend("vulkan"), ValueError);
}

}  // namespace
}  // namespace vitreo::render
