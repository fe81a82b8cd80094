// Bad input gives a clear error (or, for an empty grid, the meshes alone).
#include <filesystem>
#include <fstream>

#include "render/Error.h"
#include "render/ImageIO.h"
#include "render/impl/ShaderProgram.h"
#include "tests/render/RenderTestUtil.h"

// assimp's STL importer and OpenVDB's file reader leak a few objects when they reject a corrupt
// file (the error paths tested here); tests/lsan.supp covers Mesa, these are for this suite.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libassimp\nleak:libopenvdb\n";
}

namespace vitreo::render {
namespace {

std::string scratch(const std::string& name) {
    const std::string dir = std::string(VITREO_BINARY_DIR) + "/test-output";
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
}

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

TEST(BadInput, MissingVdbNamesTheFile) {
    const std::string path = scratch("no-such-file.vdb");
    const std::string msg = errorOf([&] { loadVdbVolume(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_THROW(loadVdbVolume(path), RenderError);
}

TEST(BadInput, CorruptVdbNamesTheFile) {
    const std::string path = scratch("corrupt.vdb");
    writeFile(path, "this is not an OpenVDB file, just some bytes \x01\x02\x03");
    EXPECT_THROW(loadVdbVolume(path), RenderError);
    const std::string msg = errorOf([&] { loadVdbVolume(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
}

TEST(BadInput, MissingOrCorruptMeshNamesTheFile) {
    const std::string missing = scratch("no-such-mesh.obj");
    EXPECT_THROW(loadMesh(missing), RenderError);
    EXPECT_NE(errorOf([&] { loadMesh(missing); }).find(missing), std::string::npos);
    const std::string corrupt = scratch("corrupt.stl");
    writeFile(corrupt, "solid broken\n facet normal 0 0 1\n  outer loop\n   vertex 0 0\n");
    EXPECT_THROW(loadMesh(corrupt), RenderError);
    EXPECT_NE(errorOf([&] { loadMesh(corrupt); }).find(corrupt), std::string::npos);
}

TEST(BadInput, ZeroSizeImage) {
    RenderSettings rs;
    rs.width = 0;
    rs.height = 48;
    EXPECT_THROW(Renderer(test::sharedContext(), rs), RenderError);
    rs.width = 64;
    rs.height = 0;
    EXPECT_NE(errorOf([&] { Renderer(test::sharedContext(), rs); }).find("64x0"),
              std::string::npos);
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
    EXPECT_THROW(r.render(cam, lights), RenderError);
    EXPECT_NE(errorOf([&] { r.render(cam, lights); }).find("NaN"), std::string::npos);
    lights.spots.clear();
    DirectionalLight sun;
    sun.colour.x() = std::numeric_limits<float>::infinity();
    lights.directionals.push_back(sun);
    EXPECT_THROW(r.render(cam, lights), RenderError);
}

TEST(BadInput, DegenerateCamera) {
    RenderSettings rs;
    rs.width = 32;
    rs.height = 24;
    Renderer r(test::sharedContext(), rs);
    EXPECT_THROW(r.render(Camera::lookAt({0, 0, 1}, {0, 0, 1}, {0, 1, 0}, 40.0f), Lights{}),
                 RenderError);
    EXPECT_THROW(r.render(Camera::lookAt({0, 0, 1}, {0, 0, 0}, {0, 0, 1}, 40.0f), Lights{}),
                 RenderError);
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
    const std::vector<std::pair<GLenum, std::string>> missing{{GL_VERTEX_SHADER, "no-such.vert"}};
    EXPECT_THROW(impl::ShaderProgram(ctx.gl(), missing), GlError);
}

TEST(BadInput, UnknownBackendName) {
    EXPECT_EQ(parseGlBackend("osmesa"), GlBackend::OSMesa);
    EXPECT_EQ(parseGlBackend("egl"), GlBackend::EGL);
    EXPECT_THROW(parseGlBackend("vulkan"), RenderError);
}

TEST(ImageIO, WritesPng8And16AndExrAtomically) {
    cv::Mat linear(8, 12, CV_32FC4, cv::Scalar(0.5f, 0.25f, 0.0f, 1.0f));
    const std::string png = scratch("io8.png"), png16 = scratch("io16.png"),
                      exr = scratch("io.exr");
    writeImage(png, linearToSrgb8(linear));
    writeImage(png16, linear, true);
    writeImage(exr, linear);
    const cv::Mat a = readImageRgba(png);
    EXPECT_EQ(a.type(), CV_8UC4);
    EXPECT_EQ(a.at<cv::Vec4b>(0, 0), cv::Vec4b(188, 137, 0, 255));  // sRGB of 0.5, 0.25
    EXPECT_EQ(readImageRgba(png16).type(), CV_16UC4);
    EXPECT_TRUE(std::filesystem::exists(exr));
    for (const auto& e : std::filesystem::directory_iterator(scratch("")))
        EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_THROW(writeImage(scratch("no-such-folder/x.png"), a), RenderError);
    EXPECT_THROW(writeImage(scratch("x.bmp"), a), RenderError);
}

}  // namespace
}  // namespace vitreo::render
