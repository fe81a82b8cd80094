#include "core/Material.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/Error.h"

namespace vitreo::core {

namespace {

const char* const kAxisName[3] = {"x", "y", "z"};

[[noreturn]] void fail(const std::string& what) {
    throw ValueError("invalid material: " + what);
}

void checkFinite(const std::array<float, 3>& v, const char* field) {
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(v[c])) {
            std::ostringstream msg;
            msg << field << "[" << kAxisName[c] << "] is " << v[c] << ", must be finite";
            fail(msg.str());
        }
    }
}

}  // namespace

Material Material::isotropic(float minDist, float maxDist, float maxShear) {
    Material m;
    m.minDist = {minDist, minDist, minDist};
    m.maxDist = {maxDist, maxDist, maxDist};
    m.maxShear = {maxShear, maxShear, maxShear};
    m.eqMinDist = {1.0f, 1.0f, 1.0f};
    m.eqMaxDist = {1.0f, 1.0f, 1.0f};
    m.eqMaxShear = {0.0f, 0.0f, 0.0f};
    return m;
}

Material Material::rigid() {
    return isotropic(1.0f, 1.0f, 0.0f);
}

void Material::validate() const {
    checkFinite(minDist, "minDist");
    checkFinite(maxDist, "maxDist");
    checkFinite(maxShear, "maxShear");
    checkFinite(eqMinDist, "eqMinDist");
    checkFinite(eqMaxDist, "eqMaxDist");
    checkFinite(eqMaxShear, "eqMaxShear");
    checkFinite(tearStretch, "tearStretch");
    checkFinite(tearCompress, "tearCompress");
    checkFinite(tearShear, "tearShear");
    for (int c = 0; c < 3; ++c) {
        std::ostringstream msg;
        const char* a = kAxisName[c];
        if (minDist[c] < 0.0f || maxShear[c] < 0.0f || eqMinDist[c] < 0.0f ||
            eqMaxShear[c] < 0.0f) {
            msg << "negative limit on axis " << a << " (minDist " << minDist[c] << ", maxShear "
                << maxShear[c] << ", eqMinDist " << eqMinDist[c] << ", eqMaxShear " << eqMaxShear[c]
                << ")";
            fail(msg.str());
        }
        if (tearStretch[c] < 0.0f || tearCompress[c] < 0.0f || tearShear[c] < 0.0f) {
            msg << "negative tear margin on axis " << a << " (tearStretch " << tearStretch[c]
                << ", tearCompress " << tearCompress[c] << ", tearShear " << tearShear[c] << ")";
            fail(msg.str());
        }
        if (minDist[c] > maxDist[c]) {
            msg << "minDist[" << a << "] = " << minDist[c] << " > maxDist[" << a
                << "] = " << maxDist[c];
            fail(msg.str());
        }
        // The rest lattice (offset 1, no shear) must satisfy the limits, or a solve from rest
        // would have to move elements nobody sponsored.
        if (minDist[c] > 1.0f || maxDist[c] < 1.0f) {
            msg << "rest offset 1 outside [minDist, maxDist] = [" << minDist[c] << ", "
                << maxDist[c] << "] on axis " << a;
            fail(msg.str());
        }
        if (eqMinDist[c] > eqMaxDist[c] || eqMinDist[c] < minDist[c] || eqMaxDist[c] > maxDist[c] ||
            eqMaxShear[c] > maxShear[c]) {
            msg << "equilibrium limits on axis " << a << " ([" << eqMinDist[c] << ", "
                << eqMaxDist[c] << "], shear " << eqMaxShear[c]
                << ") must lie inside the hard limits ([" << minDist[c] << ", " << maxDist[c]
                << "], shear " << maxShear[c] << ")";
            fail(msg.str());
        }
    }
}

Material lerp(const Material& a, const Material& b, float t) {
    auto mix = [t](const std::array<float, 3>& x, const std::array<float, 3>& y) {
        std::array<float, 3> r{};
        for (int c = 0; c < 3; ++c) r[c] = (1.0f - t) * x[c] + t * y[c];
        return r;
    };
    Material m;
    m.minDist = mix(a.minDist, b.minDist);
    m.maxDist = mix(a.maxDist, b.maxDist);
    m.maxShear = mix(a.maxShear, b.maxShear);
    m.eqMinDist = mix(a.eqMinDist, b.eqMinDist);
    m.eqMaxDist = mix(a.eqMaxDist, b.eqMaxDist);
    m.eqMaxShear = mix(a.eqMaxShear, b.eqMaxShear);
    m.tearStretch = mix(a.tearStretch, b.tearStretch);
    m.tearCompress = mix(a.tearCompress, b.tearCompress);
    m.tearShear = mix(a.tearShear, b.tearShear);
    // Interpolating between two valid materials keeps every inequality, except for float
    // rounding at the ends of an interval: clamp back inside.
    for (int c = 0; c < 3; ++c) {
        m.minDist[c] = std::min(m.minDist[c], 1.0f);
        m.maxDist[c] = std::max(m.maxDist[c], 1.0f);
        m.eqMinDist[c] = std::max(m.eqMinDist[c], m.minDist[c]);
        m.eqMaxDist[c] = std::min(m.eqMaxDist[c], m.maxDist[c]);
        m.eqMaxShear[c] = std::min(m.eqMaxShear[c], m.maxShear[c]);
    }
    return m;
}

MaterialTable MaterialTable::linearRamp(const Material& rigidEnd, const Material& softEnd,
                                        int levels) {
    if (levels < 2 || levels > 4096) {
        throw ValueError("material ramp needs 2..4096 levels, got " + std::to_string(levels));
    }
    rigidEnd.validate();
    softEnd.validate();
    MaterialTable table;
    table.materials_.reserve(static_cast<size_t>(levels));
    for (int l = 0; l < levels; ++l) {
        table.materials_.push_back(
            lerp(rigidEnd, softEnd, static_cast<float>(l) / static_cast<float>(levels - 1)));
    }
    table.rampLevels_ = levels;
    return table;
}

uint16_t MaterialTable::add(const Material& material) {
    material.validate();
    if (materials_.size() >= 65535) throw ValueError("material table full (65535 materials)");
    materials_.push_back(material);
    return static_cast<uint16_t>(materials_.size() - 1);
}

uint16_t MaterialTable::indexForSoftness(float softness) const {
    if (rampLevels_ < 2) throw ValueError("material table has no gray/density ramp");
    if (std::isnan(softness)) throw ValueError("softness is NaN");
    const float s = std::clamp(softness, 0.0f, 1.0f);
    return static_cast<uint16_t>(std::lround(s * static_cast<float>(rampLevels_ - 1)));
}

std::vector<HalfLimits> halfLimitsForAxis(const MaterialTable& table, int axis, bool equilibrium) {
    std::vector<HalfLimits> out(table.size());
    for (size_t m = 0; m < table.size(); ++m) {
        const Material& mat = table[m];
        if (equilibrium) {
            out[m] = {0.5f * mat.eqMinDist[axis], 0.5f * mat.eqMaxDist[axis],
                      0.5f * mat.eqMaxShear[axis]};
        } else {
            out[m] = {0.5f * mat.minDist[axis], 0.5f * mat.maxDist[axis],
                      0.5f * mat.maxShear[axis]};
        }
    }
    return out;
}

std::vector<HalfTear> halfTearForAxis(const MaterialTable& table, int axis) {
    std::vector<HalfTear> out(table.size());
    for (size_t m = 0; m < table.size(); ++m)
        out[m] = {0.5f * table[m].tearStretch[axis], 0.5f * table[m].tearCompress[axis],
                  0.5f * table[m].tearShear[axis]};
    return out;
}

}  // namespace vitreo::core
