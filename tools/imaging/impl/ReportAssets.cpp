#include "tools/imaging/impl/ReportAssets.h"

#include <algorithm>

#include "core/Error.h"

namespace vitreo::diff::impl {

std::string_view reportAsset(std::string_view name) {
    for (const EmbeddedAsset& a : reportAssets())
        if (name == a.name) return a.text;
    throw ValueError("no embedded report asset '" + std::string(name) + "'");
}

std::string fillTemplate(std::string_view page,
                         const std::vector<std::pair<std::string_view, std::string_view>>& values) {
    std::string out;
    std::size_t size = page.size();
    for (const auto& [key, value] : values) size += value.size();
    out.reserve(size);
    std::size_t at = 0;
    for (std::size_t open; (open = page.find("{{", at)) != std::string_view::npos;) {
        const std::size_t close = page.find("}}", open + 2);
        if (close == std::string_view::npos)
            throw ValueError("report template: unclosed '{{' at offset " + std::to_string(open));
        const std::string_view key = page.substr(open + 2, close - open - 2);
        const auto it = std::find_if(values.begin(), values.end(),
                                     [&](const auto& kv) { return kv.first == key; });
        if (it == values.end())
            throw ValueError("report template: no value for '{{" + std::string(key) + "}}'");
        out.append(page.substr(at, open - at));
        out.append(it->second);
        at = close + 2;
    }
    out.append(page.substr(at));
    return out;
}

}  // namespace vitreo::diff::impl
