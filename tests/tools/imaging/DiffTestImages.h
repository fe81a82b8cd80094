// The image pairs of the vitreo diff tests: synthetic PNG files with known content, written
// with OpenCV so that the code under test does not write its own fixtures.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "tests/tools/RunVitreo.h"

namespace vitreo::test {

// A fresh folder for one test's files under the build folder.
inline std::filesystem::path freshDir(const std::string& name) {
    const std::filesystem::path dir = testOutputDir("diff/" + name);
    std::filesystem::create_directories(dir);
    return dir;
}

// Writes a PNG whose channel c (R, G, B, A order; gray for 1) at (x, y) is value(x, y, c).
inline void writePng(const std::filesystem::path& file, int w, int h, int channels, int bits,
                     const std::function<int(int, int, int)>& value) {
    cv::Mat m(h, w, CV_MAKETYPE(bits == 16 ? CV_16U : CV_8U, channels));
    static const int kCvChannel3[] = {2, 1, 0}, kCvChannel4[] = {2, 1, 0, 3};
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) {
                const int cv = channels == 3 ? kCvChannel3[c] : channels == 4 ? kCvChannel4[c] : c;
                const int v = value(x, y, c);
                if (bits == 16)
                    m.ptr<std::uint16_t>(y)[x * channels + cv] = static_cast<std::uint16_t>(v);
                else
                    m.ptr<std::uint8_t>(y)[x * channels + cv] = static_cast<std::uint8_t>(v);
            }
    std::filesystem::create_directories(file.parent_path());
    ASSERT_TRUE(cv::imwrite(file.string(), m)) << file;
}

// Deterministic noise in [-amplitude, amplitude] (a hash of the position, no RNG state).
inline int noise(int x, int y, int c, int amplitude) {
    if (amplitude == 0) return 0;
    std::uint32_t h = static_cast<std::uint32_t>(x) * 73856093u ^
                      static_cast<std::uint32_t>(y) * 19349663u ^
                      static_cast<std::uint32_t>(c) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return static_cast<int>(h % static_cast<std::uint32_t>(2 * amplitude + 1)) - amplitude;
}

inline std::string frameName(int i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", i);
    return name;
}

// A smooth colour gradient with some structure, the base of most pairs here.
inline int gradient(int x, int y, int c) {
    return (x * 7 + y * 3 + c * 40 + (x / 8 + y / 8) % 2 * 30) % 256;
}

}  // namespace vitreo::test
