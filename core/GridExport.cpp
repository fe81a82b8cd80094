#include "core/GridExport.h"

#include <openvdb/Exceptions.h>
#include <openvdb/io/File.h>

#include <ios>
#include <string>

#include "core/Error.h"

namespace vitreo::core {

using openvdb::Coord;

openvdb::math::Transform::Ptr transformOf(const Lattice& lattice) {
    const auto& m = lattice.worldFromIndex();
    openvdb::Mat4d mat;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) mat(r, c) = m[r * 4 + c];
    }
    // OpenVDB's affine map rejects a matrix whose last column is not (0, 0, 0, 1) and a
    // (nearly) singular one (ArithmeticError); Lattice::fromBlocks checks only finiteness.
    try {
        return openvdb::math::Transform::createLinearTransform(mat);
    } catch (const openvdb::Exception& e) {
        throw ValueError(
            std::string("the lattice's index-to-world transform is not an invertible affine "
                        "map (OpenVDB: ") +
            e.what() + ")");
    }
}

openvdb::Vec3fGrid::Ptr exportDisplacement(const Lattice& lattice) {
    const auto& m = lattice.worldFromIndex();
    auto grid = openvdb::Vec3fGrid::create(openvdb::Vec3f(0.0f));
    auto acc = grid->getAccessor();
    lattice.forEachElement([&](size_t e, const Coord3& r) {
        if (lattice.removed(e)) return;
        const Vec3f p = lattice.position(e);
        const Vec3f d{p[0] - float(r[0]), p[1] - float(r[1]), p[2] - float(r[2])};
        // Row-vector convention: world offset = [dx dy dz] * M (linear part).
        openvdb::Vec3f w;
        for (int c = 0; c < 3; ++c) {
            w[c] =
                static_cast<float>(d[0] * m[0 * 4 + c] + d[1] * m[1 * 4 + c] + d[2] * m[2 * 4 + c]);
        }
        acc.setValue(Coord(r[0], r[1], r[2]), w);
    });
    grid->setTransform(transformOf(lattice));
    grid->setName("displacement");
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    return grid;
}

openvdb::Int32Grid::Ptr exportMaterial(const Lattice& lattice) {
    auto grid = openvdb::Int32Grid::create(-1);
    auto acc = grid->getAccessor();
    lattice.forEachElement([&](size_t e, const Coord3& r) {
        if (lattice.removed(e)) return;
        acc.setValue(Coord(r[0], r[1], r[2]), lattice.materialIndex(e));
    });
    grid->setTransform(transformOf(lattice));
    grid->setName("material");
    return grid;
}

openvdb::Int32Grid::Ptr exportTorn(const Lattice& lattice) {
    auto grid = openvdb::Int32Grid::create(0);
    auto acc = grid->getAccessor();
    if (lattice.tornLinks() > 0) {
        lattice.forEachElement([&](size_t e, const Coord3& r) {
            if (lattice.removed(e) || lattice.tornMask(e) == 0) return;
            acc.setValue(Coord(r[0], r[1], r[2]), lattice.tornMask(e));
        });
    }
    grid->setTransform(transformOf(lattice));
    grid->setName("torn");
    return grid;
}

void writeVdb(const Lattice& lattice, const std::string& path,
              const DensityExportOptions& options) {
    openvdb::initialize();
    openvdb::GridPtrVec grids;
    grids.push_back(exportDensity(lattice, options));
    grids.push_back(exportDisplacement(lattice));
    grids.push_back(exportMaterial(lattice));
    // OpenVDB reports a file it cannot open or write as openvdb::IoError, the stream below it
    // as std::ios_base::failure.
    try {
        openvdb::io::File file(path);
        file.write(grids);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path + ": cannot write the .vdb file (OpenVDB: " + e.what() + ")");
    } catch (const std::ios_base::failure& e) {
        throw IoError(path + ": cannot write the .vdb file (" + e.what() + ")");
    }
}

double gridMass(const openvdb::FloatGrid& grid) {
    double sum = 0.0;
    for (auto it = grid.tree().cbeginValueOn(); it; ++it) sum += *it;
    const openvdb::Vec3d vs = grid.voxelSize();
    return sum * vs.x() * vs.y() * vs.z();
}

}  // namespace vitreo::core
