// Where OpenVDB grids become the renderer's dense volumes (render/ knows no OpenVDB):
// FloatGrid -> VolumeData, and reading a float grid from a .vdb file.
#include "tools/scene/VolumeFromGrid.h"

#include <openvdb/io/File.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <mutex>

#include "core/Error.h"
#include "tools/common/MemoryBudget.h"
#include "tools/common/ReadFile.h"
#include "tools/common/StderrCapture.h"

namespace vitreo {

void checkDenseCopyFits(const openvdb::CoordBBox& box, const std::string& where) {
    // The dense copy holds the whole active bounding box: a grid of one huge tile is a few bytes
    // in its file and could be more than the machine's memory here. Per voxel: the copy's
    // float, the renderer's float of the last upload (what changed between frames) and its
    // density record of four floats (render/impl/DensityRecords.h).
    const openvdb::Coord dim = box.dim();
    const double bytesPerVoxel = 6 * sizeof(float);
    checkMemoryNeed(double(dim.x()) * double(dim.y()) * double(dim.z()) * bytesPerVoxel, where,
                    "its active region of " + std::to_string(dim.x()) + " x " +
                        std::to_string(dim.y()) + " x " + std::to_string(dim.z()) +
                        " voxels, rendered densely,",
                    "use a grid with a smaller active region");
}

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
    checkDenseCopyFits(box, "grid '" + grid.getName() + "'");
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

namespace {

// A .vdb file starts with OpenVDB's magic number, 0x56444220 ("VDB " read as a little-endian
// int32), as an int64: anything else is not a .vdb, whatever its name says.
bool hasVdbMagic(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char head[8] = {};
    in.read(reinterpret_cast<char*>(head), sizeof head);
    const unsigned char magic[8] = {0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0};
    return in.gcount() == 8 && std::equal(head, head + 8, magic);
}

std::string gridNames(openvdb::io::File& file) {
    std::string names;
    for (auto it = file.beginName(); it != file.endName(); ++it)
        names += (names.empty() ? "'" : ", '") + it.gridName() + "'";
    return names.empty() ? "none" : names;
}

openvdb::FloatGrid::Ptr readFloatGridUncaptured(const std::string& path,
                                                const std::string& gridName) {
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
    checkInputFile(path);
    if (!hasVdbMagic(path))
        throw InputError(path +
                         ": not an OpenVDB file (it does not start with the VDB magic "
                         "number)");
    openvdb::io::File file(path);
    // OpenVDB's own messages name its internals ("Map  is not registered" for a file cut in
    // the middle of a grid); what the user needs is which part of the file is bad.
    try {
        file.open(false);  // no delayed loading: a corrupt file fails here, not later
    } catch (const std::exception&) {
        throw InputError(path +
                         ": truncated or corrupt OpenVDB file (its header or grid list "
                         "cannot be read)");
    }
    openvdb::GridBase::Ptr base;
    std::string name = gridName;
    if (file.beginName() == file.endName()) {
        throw InputError(path + ": holds no grids (an empty or truncated OpenVDB file)");
    } else if (name.empty()) {
        try {
            for (auto it = file.beginName(); it != file.endName() && name.empty(); ++it)
                if (file.readGridMetadata(it.gridName())->isType<openvdb::FloatGrid>())
                    name = it.gridName();
        } catch (const std::exception&) {
            throw InputError(path +
                             ": truncated or corrupt OpenVDB file (its grid descriptors "
                             "cannot be read)");
        }
        if (name.empty())
            throw InputError(path + ": holds no float grid (its grids: " + gridNames(file) + ")");
    } else if (!file.hasGrid(name)) {
        throw InputError(path + ": has no grid named '" + name +
                         "' (its grids: " + gridNames(file) + ")");
    }
    try {
        base = file.readGrid(name);
    } catch (const std::exception&) {
        throw InputError(path + ": truncated or corrupt OpenVDB file (grid '" + name +
                         "' cannot be read to its end)");
    }
    file.close();
    auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
    if (!grid)
        throw InputError(path + ": grid '" + name + "' is a " + base->valueType() +
                         " grid (expected a float grid)");
    return grid;
}

}  // namespace

openvdb::FloatGrid::Ptr readFloatGrid(const std::string& path, const std::string& gridName) {
    // What OpenVDB prints while it reads becomes part of the one error line.
    return withStderrCaptured([&] { return readFloatGridUncaptured(path, gridName); }, "OpenVDB");
}

render::VolumeData loadVdbVolume(const std::string& path, const std::string& gridName) {
    const openvdb::FloatGrid::Ptr grid = readFloatGrid(path, gridName);
    try {
        return volumeFromGrid(*grid);
    } catch (const Error& e) {
        throw InputError(path + ": " + e.what());
    }
}

}  // namespace vitreo
