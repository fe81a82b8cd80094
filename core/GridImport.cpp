#include "core/GridImport.h"

#include <cmath>
#include <optional>
#include <sstream>

#include "core/Error.h"

namespace vitreo::core {

Lattice latticeFromGrid(const openvdb::FloatGrid& density, const MaterialTable& materials,
                        const openvdb::Int32Grid* materialIndex, const GridImportOptions& options) {
    if (!density.transform().isLinear()) {
        throw ValueError("grid '" + density.getName() + "' has a non-linear transform");
    }
    if (density.activeVoxelCount() == 0) {
        throw ValueError("grid '" + density.getName() + "' has no active voxels");
    }
    // Active tiles become voxels so that every element sits in a leaf.
    openvdb::FloatTree::Ptr voxelized;
    const openvdb::FloatTree* tree = &density.tree();
    if (density.tree().hasActiveTiles()) {
        voxelized = std::make_shared<openvdb::FloatTree>(density.tree());
        voxelized->voxelizeActiveTiles();
        tree = voxelized.get();
    }

    std::vector<VoxelBlock> blocks;
    std::vector<float> values;
    std::vector<uint16_t> material;
    blocks.reserve(tree->leafCount());
    values.reserve(density.activeVoxelCount());
    material.reserve(density.activeVoxelCount());
    std::optional<openvdb::Int32Grid::ConstAccessor> matAcc;
    if (materialIndex) matAcc.emplace(materialIndex->getConstAccessor());

    for (auto leaf = tree->cbeginLeaf(); leaf; ++leaf) {
        if (leaf->isEmpty()) continue;
        VoxelBlock block;
        const openvdb::Coord o = leaf->origin();
        block.origin = {o.x(), o.y(), o.z()};
        const auto& mask = leaf->getValueMask();
        for (int w = 0; w < 8; ++w) block.mask[w] = mask.template getWord<uint64_t>(w);
        // cbeginValueOn visits offsets in increasing order, the element order of VoxelBlock.
        for (auto it = leaf->cbeginValueOn(); it; ++it) {
            const float v = *it;
            if (!std::isfinite(v)) {
                const openvdb::Coord c = it.getCoord();
                std::ostringstream msg;
                msg << "grid '" << density.getName() << "': density at (" << c.x() << ", " << c.y()
                    << ", " << c.z() << ") is not finite";
                throw ValueError(msg.str());
            }
            values.push_back(v);
            int32_t explicitIndex = -1;
            if (matAcc) {
                int32_t m = 0;
                if (matAcc->probeValue(it.getCoord(), m)) explicitIndex = m;
            }
            if (explicitIndex >= 0) {
                if (static_cast<size_t>(explicitIndex) >= materials.size()) {
                    const openvdb::Coord c = it.getCoord();
                    std::ostringstream msg;
                    msg << "material index " << explicitIndex << " at (" << c.x() << ", " << c.y()
                        << ", " << c.z() << ") is not in the material table (" << materials.size()
                        << " entries)";
                    throw ValueError(msg.str());
                }
                material.push_back(static_cast<uint16_t>(explicitIndex));
            } else {
                const float s = options.meaning == ValueMeaning::Softness ? v : 1.0f - v;
                material.push_back(materials.indexForSoftness(s));
            }
        }
        blocks.push_back(block);
    }

    const openvdb::Mat4d m = density.transform().baseMap()->getAffineMap()->getMat4();
    std::array<double, 16> worldFromIndex{};
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) worldFromIndex[r * 4 + c] = m(r, c);
    }
    return Lattice::fromBlocks(std::move(blocks), std::move(values), std::move(material), materials,
                               worldFromIndex);
}

}  // namespace vitreo::core
