// .vdb files read into the renderer's dense volumes: a missing or corrupt file is one family
// error naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/Error.h"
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

}  // namespace
}  // namespace vitreo
