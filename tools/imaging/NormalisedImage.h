// The image that the comparisons work on: channel values normalised to [0, 1], whatever the
// file's sample type, so that one 8-bit step is 1/255 and one 16-bit step 1/65535, as in
// OpenImageIO's idiff.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace vitreo::diff {

/// A decoded image: channel values normalised to [0, 1] (v / 255 or v / 65535), interleaved,
/// row-major, channels in R, G, B, A order: 1 = gray, 2 = gray + alpha, 3 = RGB, 4 = RGBA.
struct Image {
    int width = 0, height = 0, channels = 0;
    int bitDepth = 8;  ///< of the file: 8 or 16 (32 for float files)
    std::vector<float> values;

    float at(int x, int y, int c) const {
        return values[(static_cast<std::size_t>(y) * width + x) * channels + c];
    }
    bool hasAlpha() const { return channels == 2 || channels == 4; }
    /// Colour channels: all but alpha.
    int colourChannels() const { return hasAlpha() ? channels - 1 : channels; }
};

/// Reads an 8- or 16-bit PNG (or anything else OpenCV decodes). Throws IoError naming the file
/// when it is missing, unreadable or not a decodable image.
Image readImage(const std::filesystem::path& file);
/// Decodes an encoded image held in memory; `name` is used in the error message.
Image decodeImage(std::span<const unsigned char> bytes, const std::string& name);
/// Encodes 8-bit values (gray, RGB or RGBA, in that channel order) as a PNG. Throws ValueError
/// when the size does not match the values.
std::vector<unsigned char> encodePng(int width, int height, int channels,
                                     std::span<const std::uint8_t> values);

/// Throws ValueError unless `a` and `b` are non-empty and of the same size and channel count.
void requireSameShape(const Image& a, const Image& b);

}  // namespace vitreo::diff
