// gtest main for all suites: keeps llvmpipe's shader cache (and XDG caches) out of $HOME.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

int main(int argc, char** argv) {
    const std::string cache = VITREO_TEST_CACHE_DIR;
    std::filesystem::create_directories(cache);
    setenv("MESA_SHADER_CACHE_DIR", (cache + "/mesa").c_str(), 0);
    setenv("XDG_CACHE_HOME", cache.c_str(), 0);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
