#include "tools/studies/MaterialLut.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "core/Error.h"
#include "tools/common/ReadFile.h"

namespace vitreo {

namespace fs = std::filesystem;

namespace {

// A field of the table: a finite number within +-1e30.
std::optional<double> fieldValue(const std::string& text) {
    double value = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value) ||
        std::abs(value) > 1e30)
        return std::nullopt;
    return value;
}

// The row of one line's fields; `where` is "FILE:LINE: ", `previous` the row before, if any.
LutRow parseRow(const std::vector<std::string>& f, const std::string& where,
                const LutRow* previous) {
    if (f.size() != 4)
        throw InputError(where + "expected 4 fields GRAY MIN MAX SHEAR, got " +
                         std::to_string(f.size()));
    std::array<double, 4> v{};
    for (std::size_t k = 0; k < 4; ++k) {
        const auto value = fieldValue(f[k]);
        if (!value)
            throw InputError(where + "field " + std::to_string(k + 1) + " '" + f[k] +
                             "' is not a finite number");
        v[k] = *value;
    }
    if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 255)
        throw InputError(where + "GRAY must be an integer in [0, 255], got " + f[0]);
    LutRow row{};
    row.gray = int(v[0]);
    row.limits = {float(v[1]), float(v[2]), float(v[3])};
    if (previous && row.gray <= previous->gray)
        throw InputError(where + "GRAY " + f[0] + " does not increase (previous row " +
                         std::to_string(previous->gray) + ")");
    try {
        materialOf(row.limits).validate();
    } catch (const ValueError& e) {
        throw InputError(where + e.what());
    }
    return row;
}

}  // namespace

core::Material materialOf(const MaterialLimits& l) {
    return core::Material::isotropic(l.minDist, l.maxDist, l.maxShear);
}

std::vector<LutRow> readLut(const fs::path& file) {
    std::istringstream in(readFileText(file));
    std::vector<LutRow> rows;
    std::string line;
    for (int number = 1; std::getline(in, line); ++number) {
        const std::string where = file.string() + ":" + std::to_string(number) + ": ";
        if (const std::size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
        std::replace(line.begin(), line.end(), ',', ' ');
        std::istringstream fields(line);
        std::vector<std::string> f;
        for (std::string s; fields >> s;) f.push_back(s);
        if (f.empty()) continue;
        rows.push_back(parseRow(f, where, rows.empty() ? nullptr : &rows.back()));
    }
    if (rows.empty()) throw InputError(file.string() + ": the lookup table has no rows");
    return rows;
}

core::MaterialTable tableFromLut(const std::vector<LutRow>& rows) {
    core::MaterialTable table;
    for (int g = 0; g < 256; ++g) {
        std::size_t k = 0;
        while (k + 1 < rows.size() && rows[k + 1].gray <= g) ++k;
        core::Material m = materialOf(rows[k].limits);
        if (g > rows[k].gray && k + 1 < rows.size()) {
            const float t = float(g - rows[k].gray) / float(rows[k + 1].gray - rows[k].gray);
            m = core::lerp(m, materialOf(rows[k + 1].limits), t);
        }
        table.add(m);
    }
    return table;
}

}  // namespace vitreo
