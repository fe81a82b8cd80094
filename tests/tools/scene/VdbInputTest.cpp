// .vdb files read into the renderer's dense volumes: a missing or corrupt file is one family
// error naming the file.
#include <gtest/gtest.h>

#include <openvdb/io/File.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/Error.h"
#include "tools/scene/Scene.h"
#include "tools/scene/VitreousField.h"
#include "tools/scene/VolumeFromGrid.h"

// OpenVDB's file reader leaks a few objects when it rejects a corrupt file (the error path
// tested here); tests/lsan.supp covers Mesa, this is for this suite.
extern "C" const char* __lsan_default_suppressions() {
    return "leak:libopenvdb\n";
}

namespace vitreo {
namespace {

std::string scratch(const std::string& name) {
    const std::string dir = std::string(VITREO_BINARY_DIR) + "/test-output/vdb-input";
    std::filesystem::create_directories(dir);
    return dir + "/" + name;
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

TEST(VdbInput, MissingVdbNamesTheFile) {
    const std::string path = scratch("no-such-file.vdb");
    const std::string msg = errorOf([&] { loadVdbVolume(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_THROW(loadVdbVolume(path), IoError);
}

TEST(VdbInput, CorruptVdbNamesTheFile) {
    const std::string path = scratch("corrupt.vdb");
    std::ofstream(path, std::ios::binary)
        << "this is not an OpenVDB file, just some bytes \x01\x02\x03";
    EXPECT_THROW(loadVdbVolume(path), InputError);
    const std::string msg = errorOf([&] { loadVdbVolume(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
}

// Each way a .vdb can be bad gets a message saying which, not OpenVDB's internals ("Map  is
// not registered" for a file cut in the middle of a grid).
TEST(VdbInput, EachKindOfBadFileSaysWhatIsWrong) {
    openvdb::initialize();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("gel");
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(40)), 0.5f, true);
    grid->tree().voxelizeActiveTiles();
    openvdb::Int32Grid::Ptr labels = openvdb::Int32Grid::create(0);
    labels->setName("labels");
    const std::string good = scratch("good.vdb");
    openvdb::io::File(good).write({grid, labels});
    std::ifstream in(good, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());

    const auto variant = [&](const std::string& name, const std::string& content) {
        const std::string path = scratch(name);
        std::ofstream(path, std::ios::binary) << content;
        return path;
    };
    const std::string cut = variant("cut.vdb", bytes.substr(0, bytes.size() / 2));
    const std::string cutEnd = variant("cut-end.vdb", bytes.substr(0, bytes.size() - 200));
    const std::string headerOnly = variant("header-only.vdb", bytes.substr(0, 40));
    struct Case {
        std::string path, grid, says;
    };
    for (const Case& c : {Case{cut, "gel", "truncated or corrupt OpenVDB file"},
                          Case{cutEnd, "labels",
                               "truncated or corrupt OpenVDB file (grid "
                               "'labels' cannot be read to its end)"},
                          Case{headerOnly, "gel", "holds no grids (an empty or truncated"},
                          Case{good, "density",
                               "has no grid named 'density' (its grids: 'gel', "
                               "'labels')"},
                          Case{good, "labels",
                               "grid 'labels' is a int32 grid (expected a float "
                               "grid)"}}) {
        const std::string m = errorOf([&] { loadVdbVolume(c.path, c.grid); });
        EXPECT_EQ(m.rfind(c.path + ": ", 0), 0u) << m;
        EXPECT_NE(m.find(c.says), std::string::npos) << m;
        EXPECT_EQ(m.find("registered"), std::string::npos) << m;
        EXPECT_THROW(loadVdbVolume(c.path, c.grid), InputError);
    }
    EXPECT_EQ(loadVdbVolume(good, "").dims, Eigen::Vector3i(41, 41, 41));
}

}  // namespace
}  // namespace vitreo

namespace fs = std::filesystem;

namespace vitreo {
namespace {

// One active tile standing for 2^36 voxels: a small file, far more than any machine's memory
// once made dense or voxelised. Both are refused before allocating.
TEST(VdbInput, HugeTileIsRefusedBeforeAllocating) {
    openvdb::initialize();
    openvdb::FloatGrid::Ptr grid = openvdb::FloatGrid::create(0.0f);
    grid->setName("density");
    grid->tree().fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(4095)), 1.0f, true);
    EXPECT_GT(grid->activeVoxelCount(), openvdb::Index64(1) << 35);
    const auto t0 = std::chrono::steady_clock::now();
    try {
        volumeFromGrid(*grid);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("4096 x 4096 x 4096 voxels"), std::string::npos)
            << e.what();
    }

    const fs::path dir = fs::path(VITREO_BINARY_DIR) / "test-output" / "vdb-input" / "tile";
    fs::create_directories(dir);
    openvdb::io::File(dir / "tile.vdb").write({grid});
    std::ofstream(dir / "scene.json") << R"({ "format": "vitreo-scene", "version": 1,
        "vitreous": { "source": "vdb", "file": "tile.vdb" } })";
    const Scene scene = loadScene(dir / "scene.json");
    try {
        buildVitreous(scene);
        FAIL() << "no error";
    } catch (const InputError& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("scene.json: /vitreous/file"), std::string::npos) << m;
        EXPECT_NE(m.find("GiB of memory"), std::string::npos) << m;
    }
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

}  // namespace
}  // namespace vitreo
