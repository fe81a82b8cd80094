// The diff report's page template, style sheet and script (tools/imaging/assets/), embedded at
// build time by tools/imaging/EmbedAssets.cmake.
#pragma once

#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace vitreo::diff::impl {

struct EmbeddedAsset {
    const char* name;  ///< the file name under tools/imaging/assets/
    std::string_view text;
};

/// Every embedded asset (generated).
std::span<const EmbeddedAsset> reportAssets();

/// The asset of that file name. Throws ValueError when there is none.
std::string_view reportAsset(std::string_view name);

/// `page` with each "{{key}}" replaced by its value; values are inserted as they are, never
/// searched for keys. Throws ValueError for a key without a value or an unclosed "{{".
std::string fillTemplate(std::string_view page,
                         const std::vector<std::pair<std::string_view, std::string_view>>& values);

}  // namespace vitreo::diff::impl
