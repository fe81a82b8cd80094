// Atomic output files: write to a temporary name in the same folder, then rename, so that an
// interrupted run leaves only complete files.
#pragma once

#include <filesystem>
#include <functional>
#include <span>
#include <string>

namespace vitreo {

/// A temporary name beside `target` (hidden, with the process id).
std::filesystem::path temporaryPathFor(const std::filesystem::path& target);
/// Calls `write(tmp)` and renames tmp to `target`; removes tmp when `write` throws.
void writeAtomically(const std::filesystem::path& target,
                     const std::function<void(const std::filesystem::path&)>& write);
/// Writes `text` to `target` atomically. Throws IoError naming the file.
void writeTextAtomically(const std::filesystem::path& target, const std::string& text);
/// Writes `bytes` to `target` atomically. Throws IoError naming the file.
void writeBytesAtomically(const std::filesystem::path& target,
                          std::span<const unsigned char> bytes);
/// Creates `dir` (and parents) and checks it is writable. Throws IoError naming it.
void prepareOutputFolder(const std::filesystem::path& dir);
/// Removes temporaries left in `dir` by an earlier run that was killed.
void removeStaleTemporaries(const std::filesystem::path& dir);

}  // namespace vitreo
