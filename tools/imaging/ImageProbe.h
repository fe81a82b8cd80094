// Image dimensions read from a file's header, before anything is decoded: a 20000 x 20000 PNG
// is a few kilobytes on disk and gigabytes once decoded, so its size is checked first.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>

namespace vitreo {

/// The largest image any input may be: per side, and in pixels all told (512 MiB as 8-bit RGBA
/// at most; a fundus photograph is some 4000 pixels wide).
inline constexpr int kMaxImageSide = 16384;
inline constexpr long long kMaxImagePixels = 1LL << 27;

struct ImageSize {
    long long width = 0, height = 0;
};

/// Width and height from the header of a PNG, JPEG or OpenEXR image held in `bytes` (its first
/// kilobytes suffice); nothing for other formats or a header too short to tell.
std::optional<ImageSize> probeImageSize(std::span<const unsigned char> bytes);

/// Throws InputError "`what`: an image of W x H pixels; at most ... expected" when the header
/// says the image is larger than the limits above. Formats it cannot probe pass.
void checkImageSize(std::span<const unsigned char> bytes, const std::string& what);

/// For a PNG, walks its chunks and checks each one's CRC and that the file ends with IEND, so
/// that a truncated or corrupt file is refused with what is wrong instead of reaching libpng
/// (which prints its own messages). Throws IoError "`what`: truncated PNG: ..." or "corrupt
/// PNG: ..."; other formats pass.
void checkPngIntegrity(std::span<const unsigned char> bytes, const std::string& what);

/// checkImageSize and checkPngIntegrity for a file. Throws IoError naming the file when it is
/// not a readable regular file.
void checkImageFile(const std::filesystem::path& file, const std::string& what);

}  // namespace vitreo
