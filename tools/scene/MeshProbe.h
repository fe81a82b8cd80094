// Mesh files sized from what they declare, before assimp reads them: a PLY header that
// declares two billion vertices in a file of a hundred bytes makes the importer reserve them
// all (gigabytes), and a binary STL's triangle count must match its length.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace vitreo {

/// The largest mesh file a scene may name: an instrument mesh is a few megabytes.
inline constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t(256) << 20;
/// The most vertices or faces a PLY or STL header may declare.
inline constexpr std::uint64_t kMaxMeshElements = std::uint64_t(1) << 25;

/// Checks that `file` is a regular file of at most kMaxMeshFileBytes and, for PLY and STL, that
/// the counts its header declares fit in its length and under kMaxMeshElements. Throws
/// InputError "`where` (FILE): ..." saying what is wrong (truncated, not a PLY file, ...).
void checkMeshFile(const std::filesystem::path& file, const std::string& where);

}  // namespace vitreo
