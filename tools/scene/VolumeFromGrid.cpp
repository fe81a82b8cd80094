// Where OpenVDB grids become the renderer's dense volumes (render/ knows no OpenVDB):
// FloatGrid -> VolumeData, and reading a float grid from a .vdb file.
#include "tools/scene/VolumeFromGrid.h"

#include <openvdb/io/File.h>

#include <algorithm>
#include <filesystem>
#include <mutex>

#include "core/Error.h"
#include "tools/common/PhysicalMemory.h"

namespace vitreo {

render::VolumeData volumeFromGrid(const openvdb::FloatGrid& grid) {
    render::VolumeData out;
    const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
    if (grid.activeVoxelCount() == 0 || box.empty()) return out;
    const openvdb::math::Transform& xform = grid.transform();
    if (!xform.isLinear())
        throw ValueError("grid '" + grid.getName() +
                         "': only linear transforms can be rendered (not a frustum)");
    // OpenVDB matrices act on row vectors (v * M): transpose into Eigen's column convention.
    const openvdb::Mat4d m = xform.baseMap()->getAffineMap()->getMat4();
    Eigen::Matrix4f worldFromVdbIndex;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) worldFromVdbIndex(r, c) = static_cast<float>(m(c, r));
    const openvdb::Coord lo = box.min();
    const openvdb::Coord dim = box.dim();
    // The dense copy holds the whole active bounding box: a grid of one huge tile is a few bytes
    // in its file and could be more than the machine's memory here.
    const double denseBytes = double(dim.x()) * double(dim.y()) * double(dim.z()) * sizeof(float);
    if (denseBytes > 0.5 * physicalMemoryBytes())
        throw ValueError("grid '" + grid.getName() + "': its active region of " +
                         std::to_string(dim.x()) + " x " + std::to_string(dim.y()) + " x " +
                         std::to_string(dim.z()) + " voxels would need " +
                         std::to_string(int(denseBytes / (1 << 30))) +
                         " GiB to render densely (expected at most half of the machine's memory)");
    out.dims = Eigen::Vector3i(dim.x(), dim.y(), dim.z());
    out.worldFromIndex.matrix() = worldFromVdbIndex;
    out.worldFromIndex.translate(Eigen::Vector3f(float(lo.x()), float(lo.y()), float(lo.z())));
    out.density.assign(out.voxelCount(), 0.0f);
    // Copy leaf by leaf (only the active region holds data); tiles are filled densely.
    const float background = std::max(grid.background(), 0.0f);
    if (background != 0.0f) std::fill(out.density.begin(), out.density.end(), background);
    auto put = [&](const openvdb::Coord& c, float v) {
        const int x = c.x() - lo.x(), y = c.y() - lo.y(), z = c.z() - lo.z();
        if (x < 0 || y < 0 || z < 0 || x >= out.dims.x() || y >= out.dims.y() || z >= out.dims.z())
            return;
        out.at(x, y, z) = std::isfinite(v) ? std::max(v, 0.0f) : 0.0f;
    };
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        if (it.isVoxelValue()) {
            put(it.getCoord(), *it);
        } else {
            openvdb::CoordBBox tile;
            it.getBoundingBox(tile);
            tile.intersect(box);
            for (auto c = tile.begin(); c; ++c) put(*c, *it);
        }
    }
    out.maxDensity = *std::max_element(out.density.begin(), out.density.end());
    return out;
}

render::VolumeData loadVdbVolume(const std::string& path, const std::string& gridName) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
    if (!std::filesystem::exists(path)) throw IoError(path + ": no such file");
    openvdb::GridBase::Ptr base;
    try {
        openvdb::io::File file(path);
        file.open(false);  // no delayed loading: a corrupt file fails here, not later
        if (gridName.empty()) {
            for (auto it = file.beginName(); it != file.endName() && !base; ++it) {
                openvdb::GridBase::Ptr g = file.readGrid(it.gridName());
                if (g->isType<openvdb::FloatGrid>()) base = g;
            }
            if (!base) throw InputError(path + ": holds no float grid");
        } else {
            if (!file.hasGrid(gridName))
                throw InputError(path + ": has no grid named '" + gridName + "'");
            base = file.readGrid(gridName);
            if (!base->isType<openvdb::FloatGrid>())
                throw InputError(path + ": grid '" + gridName + "' is not a float grid");
        }
        file.close();
    } catch (const openvdb::Exception& e) {
        throw InputError(path + ": cannot read the .vdb file (" + e.what() + ")");
    } catch (const std::ios_base::failure& e) {
        throw InputError(path + ": cannot read the .vdb file (" + e.what() + ")");
    }
    try {
        return volumeFromGrid(*openvdb::gridPtrCast<openvdb::FloatGrid>(base));
    } catch (const ValueError& e) {
        throw InputError(path + ": " + e.what());
    }
}

}  // namespace vitreo
