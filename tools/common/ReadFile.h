// Reading a whole input file, once and carefully: only regular files, and only up to a size
// limit, so that a folder, a FIFO or /dev/zero given as input gets a clear error instead of a
// hang or a runaway allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace vitreo {

/// The default cap on any one input file: scene files, images and meshes are far smaller.
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t(1) << 30;  // 1 GiB

/// The whole content of `file` as bytes. Throws IoError naming the file when it is missing,
/// not a regular file (a folder, a device), larger than `maxBytes`, or cannot be read.
std::vector<unsigned char> readFileBytes(const std::filesystem::path& file,
                                         std::uintmax_t maxBytes = kMaxInputFileBytes);
/// The same as text.
std::string readFileText(const std::filesystem::path& file,
                         std::uintmax_t maxBytes = kMaxInputFileBytes);
/// Checks what readFileBytes checks, without reading: `file` exists, is a regular file and is
/// at most `maxBytes` long. Returns its size. Throws IoError naming the file.
std::uintmax_t checkInputFile(const std::filesystem::path& file,
                              std::uintmax_t maxBytes = kMaxInputFileBytes);

}  // namespace vitreo
