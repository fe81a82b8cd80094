// Hostile scene files: what a scene names is probed (meshes' and images' headers, regular files
// of bounded size), its arrays are bounded, its text is UTF-8. Each kind is one InputError that
// names the file and the place, found before anything is made from the scene.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/Error.h"
#include "tools/scene/Scene.h"

namespace fs = std::filesystem;

namespace vitreo {
namespace {

// A folder of its own for each test (ctest runs them as parallel processes).
fs::path testDir() {
    const fs::path dir = fs::path(VITREO_BINARY_DIR) / "test-scenes" / "hostile" /
                         ::testing::UnitTest::GetInstance()->current_test_info()->name();
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

void writeBytes(const fs::path& file, const std::string& bytes) {
    std::ofstream(file, std::ios::binary) << bytes;
}

// The message loadScene throws for `text` written as DIR/scene.json.
std::string errorOf(const fs::path& dir, const std::string& text) {
    writeBytes(dir / "scene.json", text);
    try {
        loadScene(dir / "scene.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "no error";
}

const std::string kHead = R"({ "format": "vitreo-scene", "version": 1, )";

std::string instrumentWithMesh(const std::string& mesh) {
    return kHead + R"("instruments": [ { "type": "vitrector", "mesh": ")" + mesh +
           R"(", "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] } ] })";
}

std::string repeat(const std::string& item, int n) {
    std::string out;
    for (int i = 0; i < n; ++i) out += (i ? ", " : "") + item;
    return out;
}

TEST(HostileScene, BytesThatAreNotUtf8AreRefusedWhereTheyStand) {
    const fs::path dir = testDir();
    // A Latin-1 byte, an overlong '/', a UTF-16 surrogate encoded in UTF-8.
    for (const std::string& bad :
         {std::string("\xff"), std::string("\xc0\xaf"), std::string("\xed\xa0\x80")}) {
        const std::string m = errorOf(dir, kHead + "\n  \"title\": \"a" + bad + "b\" }");
        EXPECT_NE(m.find("scene.json:2:14: a byte that is not UTF-8"), std::string::npos) << m;
    }
    // Well-formed UTF-8 is text like any other.
    EXPECT_EQ(errorOf(dir, kHead + R"("title": "Glaskörper, 硝子体" })"), "no error");
}

TEST(HostileScene, ArraysAreBoundedWithTheirPath) {
    const fs::path dir = testDir();
    const std::string instrument =
        R"({ "type": "other", "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] })";
    std::string m = errorOf(dir, kHead + R"("instruments": [ )" +
                                     repeat(instrument, int(kMaxInstruments) + 1) + " ] }");
    EXPECT_NE(m.find("scene.json: /instruments: expected an array of 0 to 16 objects, got 17"),
              std::string::npos)
        << m;
    const std::string region = R"({ "center_mm": [0, 0, 0], "radius_mm": 1, "density": 0.5 })";
    m = errorOf(dir, kHead + R"("vitreous": { "regions": [ )" +
                         repeat(region, int(kMaxRegions) + 1) + " ] } }");
    EXPECT_NE(m.find("/vitreous/regions: expected an array of 0 to 256 objects, got 257"),
              std::string::npos)
        << m;
    const std::string key = R"({ "time": T, "position_mm": [0, 0, 40], "target_mm": [0, 0, 0] })";
    std::string keys;
    for (std::size_t i = 0; i <= kMaxKeyframes; ++i) {
        std::string k = key;
        k.replace(k.find('T'), 1, std::to_string(i));
        keys += (i ? "," : "") + k;
    }
    m = errorOf(dir, kHead + R"("camera": { "keyframes": [ )" + keys + " ] } }");
    EXPECT_NE(m.find("/camera/keyframes: expected an array of 1 to 10000 objects, got 10001"),
              std::string::npos)
        << m;
}

TEST(HostileScene, MoreLampsThanTheRendererShadesAreRefused) {
    const fs::path dir = testDir();
    const std::string pipe =
        R"({ "type": "light_pipe", "keyframes": [ { "tip_mm": [0, 0, 0], "direction": [0, 0, -1] } ] })";
    const std::string m = errorOf(dir, kHead + R"("instruments": [ )" + repeat(pipe, 3) + " ] }");
    EXPECT_NE(m.find("scene.json: /instruments/2/type: a light pipe beyond the 2 lamps"),
              std::string::npos)
        << m;
}

TEST(HostileScene, MeshHeadersAreCheckedAgainstTheFile) {
    const fs::path dir = testDir();
    // A PLY whose header declares two billion vertices in a file of a hundred bytes: assimp
    // would reserve them all.
    writeBytes(dir / "huge.ply",
               "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
               "property float x\nend_header\n" +
                   std::string(100, '\1'));
    std::string m = errorOf(dir, instrumentWithMesh("huge.ply"));
    EXPECT_NE(m.find("scene.json: /instruments/0/mesh ("), std::string::npos) << m;
    EXPECT_NE(m.find("declares '2000000000' entries"), std::string::npos) << m;
    // Within the count limit but longer than the file: truncated.
    writeBytes(dir / "short.ply",
               "ply\nformat ascii 1.0\nelement vertex 1000\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n0 0 0\n");
    m = errorOf(dir, instrumentWithMesh("short.ply"));
    EXPECT_NE(m.find("truncated PLY mesh: its header declares 1000 vertex entries"),
              std::string::npos)
        << m;
    writeBytes(dir / "words.ply", "just some words\n");
    EXPECT_NE(errorOf(dir, instrumentWithMesh("words.ply")).find("not a PLY mesh"),
              std::string::npos);
    // A binary STL's count must match its length; text that is not "solid ..." is no STL.
    std::string stl(84, '\0');
    stl[80] = '\x10';
    writeBytes(dir / "bad.stl", stl + std::string(50, '\0'));
    m = errorOf(dir, instrumentWithMesh("bad.stl"));
    EXPECT_NE(m.find("not an STL mesh"), std::string::npos) << m;
    writeBytes(dir / "empty.obj", "");
    EXPECT_NE(errorOf(dir, instrumentWithMesh("empty.obj")).find("an empty file (expected a mesh)"),
              std::string::npos);
    // Larger than any instrument mesh (a sparse file: no disk is used).
    {
        std::ofstream big(dir / "big.obj", std::ios::binary);
        big << "v 0 0 0\n";
    }
    fs::resize_file(dir / "big.obj", (std::uintmax_t(300) << 20));
    m = errorOf(dir, instrumentWithMesh("big.obj"));
    EXPECT_NE(m.find("too large (314572800 bytes; at most 268435456 expected)"), std::string::npos)
        << m;
    fs::create_directories(dir / "folder.obj");
    EXPECT_NE(errorOf(dir, instrumentWithMesh("folder.obj")).find("/instruments/0/mesh"),
              std::string::npos);
}

TEST(HostileScene, AnEmptyFundusImageIsNamedAsSuch) {
    const fs::path dir = testDir();
    writeBytes(dir / "empty.png", "");
    const std::string m = errorOf(dir, kHead + R"("eye": { "fundus_image": "empty.png" } })");
    EXPECT_NE(m.find("scene.json: /eye/fundus_image"), std::string::npos) << m;
    EXPECT_NE(m.find("an empty file (expected an image)"), std::string::npos) << m;
}

TEST(HostileScene, SceneTextReadsAsTheSameFileWould) {
    const fs::path file = fs::path(VITREO_SOURCE_DIR) / "scenes" / "default.json";
    std::ifstream in(file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const Scene a = loadScene(file), b = loadSceneText(text, file);
    EXPECT_EQ(a.title, b.title);
    EXPECT_EQ(a.instruments.size(), b.instruments.size());
    EXPECT_EQ(a.instruments[0].mesh, b.instruments[0].mesh);
    EXPECT_THROW(loadSceneText("{", file), InputError);
}

}  // namespace
}  // namespace vitreo
