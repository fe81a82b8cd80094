// How much memory vitreo may plan to use. Inputs whose size is only known from their content
// (a lattice from a .vdb's active voxels, a dense copy of a grid for the renderer) are
// estimated and refused before anything large is allocated when the estimate exceeds the
// budget: by default three quarters of the machine's physical memory, or what `--max-memory`
// of render, simulate and shadow-study says.
#pragma once

#include <optional>
#include <string>

namespace vitreo {

/// The share of physical memory that the budget is by default.
inline constexpr double kDefaultMemoryShare = 0.75;

/// Bytes of physical memory (8 GB when the system does not say).
double physicalMemoryBytes();
/// The process's peak resident memory so far, MiB (what summary.json reports).
double peakRssMb();

/// The budget in bytes.
double memoryBudgetBytes();

/// Bytes of a `--max-memory` value such as "4G", "512M", "1.5GiB", "800MB" or a byte count (K,
/// M, G, T and their KB, KiB, ... forms all powers of 1024). Throws UsageError naming `option`
/// for anything else, or a size under 16 MiB.
double parseMemorySize(const std::string& text, const std::string& option = "--max-memory");

/// Sets the budget (from --max-memory); nothing: back to the default share.
void setMemoryBudget(std::optional<double> bytes);

/// Throws InputError "`where`: `what` would need about X GiB of memory, more than the budget
/// of Y GiB (where the budget comes from); `remedy`" when `bytes` exceeds the budget.
void checkMemoryNeed(double bytes, const std::string& where, const std::string& what,
                     const std::string& remedy);

}  // namespace vitreo
