// Small lattices for the core tests, built without OpenVDB.
#pragma once

#include <cmath>
#include <functional>
#include <map>
#include <vector>

#include "core/ChainMail.h"
#include "core/Lattice.h"
#include "core/Material.h"

namespace vitreo::core::test {

/// Lattice over the voxels (i, j, k) in [0, n) for which `keep` holds, material index from
/// `material` (into `table`), density 1.
inline Lattice makeLattice(int nx, int ny, int nz, const MaterialTable& table,
                           const std::function<uint16_t(int, int, int)>& material,
                           const std::function<bool(int, int, int)>& keep = {}) {
    std::map<std::array<int32_t, 3>, VoxelBlock> blocks;
    for (int i = 0; i < nx; ++i) {
        for (int j = 0; j < ny; ++j) {
            for (int k = 0; k < nz; ++k) {
                if (keep && !keep(i, j, k)) continue;
                VoxelBlock& b = blocks[{i & ~7, j & ~7, k & ~7}];
                b.origin = {i & ~7, j & ~7, k & ~7};
                b.mask[i & 7] |= uint64_t{1} << (((j & 7) << 3) | (k & 7));
            }
        }
    }
    std::vector<VoxelBlock> list;
    std::vector<float> density;
    std::vector<uint16_t> mat;
    for (const auto& [key, b] : blocks) {
        list.push_back(b);
        for (int w = 0; w < 8; ++w) {
            for (uint64_t m = b.mask[w]; m; m &= m - 1) {
                const int bit = __builtin_ctzll(m);
                mat.push_back(
                    material(b.origin[0] + w, b.origin[1] + (bit >> 3), b.origin[2] + (bit & 7)));
                density.push_back(1.0f);
            }
        }
    }
    return Lattice::fromBlocks(std::move(list), std::move(density), std::move(mat), table,
                               {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
}

/// Soft gel (index 0) and a stiff material (index 1).
inline MaterialTable softAndStiff() {
    MaterialTable t;
    t.add(Material::isotropic(0.8f, 1.25f, 0.3f));
    t.add(Material::isotropic(0.99f, 1.01f, 0.01f));
    return t;
}

inline std::vector<float> snapshot(const Lattice& l) {
    std::vector<float> v;
    v.reserve(l.size() * 3);
    for (int c = 0; c < 3; ++c) v.insert(v.end(), l.positions(c), l.positions(c) + l.size());
    return v;
}

inline float maxDifference(const std::vector<float>& a, const std::vector<float>& b) {
    float m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::fabs(a[i] - b[i]));
    return m;
}

}  // namespace vitreo::core::test
