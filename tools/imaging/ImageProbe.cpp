#include "tools/imaging/ImageProbe.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <vector>

#include "core/Error.h"
#include "tools/common/ReadFile.h"

namespace vitreo {

namespace {

std::uint32_t bigEndian(std::span<const unsigned char> b, std::size_t at, int bytes) {
    std::uint32_t v = 0;
    for (int i = 0; i < bytes; ++i) v = (v << 8) | b[at + std::size_t(i)];
    return v;
}

std::int32_t littleEndian32(std::span<const unsigned char> b, std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | b[at + std::size_t(i)];
    return std::int32_t(v);
}

// PNG: the signature, then the IHDR chunk: width and height, 4 bytes each, big-endian.
std::optional<ImageSize> probePng(std::span<const unsigned char> b) {
    static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    if (b.size() < 24 || std::memcmp(b.data(), kSignature, 8) != 0) return std::nullopt;
    if (std::memcmp(b.data() + 12, "IHDR", 4) != 0) return std::nullopt;
    return ImageSize{bigEndian(b, 16, 4), bigEndian(b, 20, 4)};
}

// JPEG: segments after the SOI marker until a start-of-frame, which holds height and width.
std::optional<ImageSize> probeJpeg(std::span<const unsigned char> b) {
    if (b.size() < 4 || b[0] != 0xff || b[1] != 0xd8) return std::nullopt;
    std::size_t at = 2;
    while (at + 4 <= b.size()) {
        if (b[at] != 0xff) return std::nullopt;
        const unsigned char marker = b[at + 1];
        if (marker == 0xff) {  // fill byte
            ++at;
            continue;
        }
        if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) {  // no length
            at += 2;
            continue;
        }
        const std::size_t length = bigEndian(b, at + 2, 2);
        const bool startOfFrame =
            marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
        if (startOfFrame) {
            if (at + 9 > b.size()) return std::nullopt;
            return ImageSize{bigEndian(b, at + 7, 2), bigEndian(b, at + 5, 2)};
        }
        if (length < 2) return std::nullopt;
        at += 2 + length;
    }
    return std::nullopt;
}

// OpenEXR: magic and version, then attributes (name, type, size, value) up to an empty name;
// dataWindow is a box2i of four little-endian int32 (xMin, yMin, xMax, yMax).
std::optional<ImageSize> probeExr(std::span<const unsigned char> b) {
    static const unsigned char kMagic[4] = {0x76, 0x2f, 0x31, 0x01};
    if (b.size() < 8 || std::memcmp(b.data(), kMagic, 4) != 0) return std::nullopt;
    std::size_t at = 8;
    auto readString = [&](std::string& out) {
        out.clear();
        while (at < b.size() && b[at] != 0) out += char(b[at++]);
        if (at >= b.size()) return false;
        ++at;
        return true;
    };
    std::string name, type;
    while (readString(name) && !name.empty()) {
        if (!readString(type) || at + 4 > b.size()) return std::nullopt;
        const std::size_t size = std::size_t(std::uint32_t(littleEndian32(b, at)));
        at += 4;
        if (at + size > b.size()) return std::nullopt;
        if (name == "dataWindow" && type == "box2i" && size == 16) {
            const long long w = (long long)littleEndian32(b, at + 8) - littleEndian32(b, at) + 1;
            const long long h =
                (long long)littleEndian32(b, at + 12) - littleEndian32(b, at + 4) + 1;
            return ImageSize{w, h};
        }
        at += size;
    }
    return std::nullopt;
}

// CRC-32 as PNG defines it (ISO 3309, polynomial 0xedb88320), over a chunk's type and data.
std::uint32_t crc32(std::span<const unsigned char> bytes) {
    static const auto table = [] {
        std::array<std::uint32_t, 256> t{};
        for (std::uint32_t n = 0; n < 256; ++n) {
            std::uint32_t c = n;
            for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
            t[n] = c;
        }
        return t;
    }();
    std::uint32_t c = 0xffffffffu;
    for (unsigned char b : bytes) c = table[(c ^ b) & 0xff] ^ (c >> 8);
    return c ^ 0xffffffffu;
}

}  // namespace

std::optional<ImageSize> probeImageSize(std::span<const unsigned char> bytes) {
    if (auto s = probePng(bytes)) return s;
    if (auto s = probeJpeg(bytes)) return s;
    return probeExr(bytes);
}

void checkImageSize(std::span<const unsigned char> bytes, const std::string& what) {
    const std::optional<ImageSize> s = probeImageSize(bytes);
    if (!s) return;
    if (s->width <= 0 || s->height <= 0)
        throw InputError(what + ": an image of " + std::to_string(s->width) + " x " +
                         std::to_string(s->height) + " pixels (expected at least 1 x 1)");
    if (s->width > kMaxImageSide || s->height > kMaxImageSide ||
        s->width * s->height > kMaxImagePixels)
        throw InputError(what + ": an image of " + std::to_string(s->width) + " x " +
                         std::to_string(s->height) + " pixels (expected at most " +
                         std::to_string(kMaxImageSide) + " per side and " +
                         std::to_string(kMaxImagePixels) + " pixels in all)");
}

void checkPngIntegrity(std::span<const unsigned char> b, const std::string& what) {
    if (!probePng(b)) return;
    std::size_t at = 8;
    while (true) {
        if (at + 8 > b.size())
            throw IoError(what + ": truncated PNG: it ends at byte " + std::to_string(b.size()) +
                          " without an IEND chunk");
        const std::size_t length = bigEndian(b, at, 4);
        const std::string type(reinterpret_cast<const char*>(b.data() + at + 4), 4);
        if (length > b.size() || at + 12 + length > b.size())
            throw IoError(what + ": truncated PNG: chunk '" + type + "' at byte " +
                          std::to_string(at) + " runs past the end of the file");
        const std::uint32_t stored = bigEndian(b, at + 8 + length, 4);
        if (crc32(b.subspan(at + 4, length + 4)) != stored)
            throw IoError(what + ": corrupt PNG: chunk '" + type + "' at byte " +
                          std::to_string(at) + " fails its CRC check");
        if (type == "IEND") return;
        at += 12 + length;
    }
}

void checkImageFile(const std::filesystem::path& file, const std::string& what) {
    // A PNG is read whole to check its chunks (images are capped by checkInputFile's size);
    // the other headers probed here sit in the first few KiB.
    if (checkInputFile(file) == 0) throw InputError(what + ": an empty file (expected an image)");
    std::vector<unsigned char> head(64 * 1024);
    {
        std::ifstream in(file, std::ios::binary);
        if (!in) throw IoError(file.string() + ": cannot open");
        in.read(reinterpret_cast<char*>(head.data()), std::streamsize(head.size()));
        head.resize(std::size_t(in.gcount()));
    }
    checkImageSize(head, what);
    if (probePng(head)) checkPngIntegrity(readFileBytes(file), what);
}

}  // namespace vitreo
