// Per-element material limits of Enhanced ChainMail (Schill et al. 1999, Fig. 3-5) and the
// lookup table that maps a gray value or density to a material (Fig. 6).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vitreo::core {

/// Limits one element contributes to its links, per coordinate axis c (0 = x, 1 = y, 2 = z),
/// in voxel units. For the neighbour along +c the c-offset must stay in [minDist[c],
/// maxDist[c]] (compression / stretch, the paper's deltaMinX / deltaMaxX); for a neighbour along
/// another axis the c-offset must stay in [-maxShear[c], +maxShear[c]] (shear, the paper's
/// deltaVertX / deltaHorzY). Indexing shear by the offset's coordinate keeps each axis solve
/// self-contained: solving x only needs minDist[0], maxDist[0], maxShear[0].
/// The equilibrium limits are the narrower intervals elastic relaxation (Gibson 1997) moves
/// the offsets back into.
struct Material {
    std::array<float, 3> minDist{0.8f, 0.8f, 0.8f};
    std::array<float, 3> maxDist{1.2f, 1.2f, 1.2f};
    std::array<float, 3> maxShear{0.2f, 0.2f, 0.2f};
    std::array<float, 3> eqMinDist{1.0f, 1.0f, 1.0f};
    std::array<float, 3> eqMaxDist{1.0f, 1.0f, 1.0f};
    std::array<float, 3> eqMaxShear{0.0f, 0.0f, 0.0f};
    /// Tear margins (voxels, >= 0): how far past its hard limits the instruments' constraints
    /// may force a link before it breaks, along the link axis (stretch beyond maxDist,
    /// compression below minDist) and across it (shear), combined from both elements like the hard
    /// limits. 0, the default: the hard limits are where a link breaks. ChainMail's hard limits are
    /// by construction the largest deformation a link takes (Schill et al. 1999: the material's
    /// maximum stretch, compression and shear); the model has no state for a link beyond them, so
    /// a constraint that forces one further must break it (see core/Tearing.h).
    std::array<float, 3> tearStretch{0.0f, 0.0f, 0.0f};
    std::array<float, 3> tearCompress{0.0f, 0.0f, 0.0f};
    std::array<float, 3> tearShear{0.0f, 0.0f, 0.0f};

    /// Same limits on all three axes; the equilibrium interval is the rest state (offset 1 along
    /// the link axis, no shear).
    static Material isotropic(float minDist, float maxDist, float maxShear);
    /// min = max = 1 and zero shear: the element keeps its rest offsets to equally rigid
    /// neighbours, so a rigid region moves as one block.
    static Material rigid();

    /// Throws ValueError naming the offending field unless every limit is finite,
    /// 0 <= minDist <= 1 <= maxDist, maxShear >= 0 and each equilibrium interval lies inside
    /// its hard interval (so the rest state is valid and relaxation targets reachable states).
    void validate() const;
};

/// Linear interpolation of every limit: (1 - t) * a + t * b.
Material lerp(const Material& a, const Material& b, float t);

/// Materials by index (element material indices are uint16). Built either as a linear ramp
/// between a rigid and a soft end (the paper's Fig. 6: black pixels rigid, white soft) with
/// `levels` entries at indices [0, levels), or from explicit materials appended with add().
class MaterialTable {
public:
    MaterialTable() = default;
    /// `levels` materials, index l having softness l / (levels - 1): 0 is `rigidEnd`, the last
    /// is `softEnd`. Both ends are validated.
    static MaterialTable linearRamp(const Material& rigidEnd, const Material& softEnd,
                                    int levels = 256);

    /// Appends an explicit material (validated) and returns its index.
    uint16_t add(const Material& material);

    /// Index of the ramp level nearest to softness s in [0, 1] (0 rigid, 1 soft; clamped).
    /// Throws ValueError if the table has no ramp or s is NaN.
    uint16_t indexForSoftness(float softness) const;

    const Material& operator[](size_t index) const { return materials_[index]; }
    size_t size() const { return materials_.size(); }
    int rampLevels() const { return rampLevels_; }

private:
    std::vector<Material> materials_;
    int rampLevels_ = 0;
};

/// Limits of one link for one solve axis, already combined from both elements.
///
/// Link rule (Fig. 5, "the contributions of both neighbours combine"): each element contributes
/// half of the link, so a link limit is the average of its two elements' limits,
///   lo = (minDist_a + minDist_b) / 2,  hi = (maxDist_a + maxDist_b) / 2,
///   shear = (maxShear_a + maxShear_b) / 2.
/// A link between two rigid elements is rigid; a rigid-soft link is half as soft as soft-soft.
struct HalfLimits {
    float lo;     ///< half of minDist[c]
    float hi;     ///< half of maxDist[c]
    float shear;  ///< half of maxShear[c]
};

/// Half of an element's tear margins on one axis (Material::tearStretch, tearCompress,
/// tearShear).
struct HalfTear {
    float stretch;
    float compress;
    float shear;
};

/// Per-axis table of half tear margins, indexed by material.
std::vector<HalfTear> halfTearForAxis(const MaterialTable& table, int axis);

/// Per-axis table of half limits, indexed by material: a link limit is the sum of the two
/// elements' entries. `equilibrium` picks the relaxation intervals instead of the hard ones.
std::vector<HalfLimits> halfLimitsForAxis(const MaterialTable& table, int axis,
                                          bool equilibrium = false);

}  // namespace vitreo::core
