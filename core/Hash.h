// FNV-1a (Fowler, Noll, Vo), 64 bit: a stable, fast fingerprint of bytes, the same on every
// machine and build. Used to tell whether an input changed, or that a solve gave the same
// bytes, never for security.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace vitreo {

inline constexpr std::uint64_t kFnv1aOffset = 0xcbf29ce484222325ull;  // 14695981039346656037
inline constexpr std::uint64_t kFnv1aPrime = 0x100000001b3ull;        // 1099511628211

/// Continues the FNV-1a hash `h` over `size` bytes at `data`.
inline std::uint64_t fnv1a(const void* data, std::size_t size, std::uint64_t h = kFnv1aOffset) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h = (h ^ bytes[i]) * kFnv1aPrime;
    return h;
}

inline std::uint64_t fnv1a(std::string_view text, std::uint64_t h = kFnv1aOffset) {
    return fnv1a(text.data(), text.size(), h);
}

}  // namespace vitreo
