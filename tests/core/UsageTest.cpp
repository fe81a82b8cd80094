// The core API end to end, as the scene glue (tools/scene) uses it.
#include <gtest/gtest.h>
#include "core/VdbGrids.h"

#include "core/ChainMail.h"
#include "core/Cutting.h"
#include "core/GridExport.h"
#include "core/GridImport.h"
#include "core/Relaxation.h"

namespace vitreo::core {
namespace {

TEST(Usage, GrabSolveRelaxCutExport) {
    // A 24^3 gel block (density 0.2) with a denser core, and an explicit material region.
    auto density = openvdb::FloatGrid::create(0.0f);
    auto material = openvdb::Int32Grid::create(-1);
    auto d = density->getAccessor();
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 24; ++j)
            for (int k = 0; k < 24; ++k) d.setValue({i, j, k}, i > 8 && i < 16 ? 0.9f : 0.2f);
    for (int j = 0; j < 24; ++j) material->tree().setValue({23, j, 12}, 256);  // rigid rim

    MaterialTable table = MaterialTable::linearRamp(Material::rigid(), Material{});  // 0..255
    table.add(Material::rigid());                                                    // 256
    Lattice lattice = latticeFromGrid(*density, table, material.get());

    // Grab one element and push a patch with an instrument. A sponsor prescribes all three
    // coordinates, so the two must not pull against each other (then links stay violated
    // and checkLinks reports them): the grab's wave dies out before it reaches the patch.
    std::vector<Sponsor> sponsors{{uint32_t(lattice.find({0, 12, 12})), {-1.5f, 13.0f, 12.0f}}};
    for (int j = 4; j < 8; ++j)
        sponsors.push_back({uint32_t(lattice.find({12, j, 23})), {12.0f, float(j), 22.0f}});
    ChainMailSolver solver({.order = Order::Enhanced});
    const SolveStats stats = solver.solve(lattice, sponsors);
    EXPECT_GT(stats.elementsTouched, 100u);
    EXPECT_EQ(checkLinks(lattice).violated, 0u);

    std::vector<uint32_t> held;
    for (const Sponsor& s : sponsors) held.push_back(s.element);
    const RelaxStats relaxed = relax(lattice, {.iterations = 5}, held);
    EXPECT_LE(relaxed.energyAfter, relaxed.energyBefore);

    EXPECT_GT(cutCapsule(lattice, {12.0f, 12.0f, -2.0f}, {12.0f, 12.0f, 10.0f}, 2.5f), 0u);
    solver.solve(lattice, sponsors);  // later solves ignore the removed elements
    EXPECT_EQ(checkLinks(lattice).violated, 0u);

    EXPECT_LT(lattice.find({12, 12, 5}), 0);  // cut out

    const openvdb::FloatGrid::Ptr deformed = exportDensity(lattice);
    const openvdb::Vec3fGrid::Ptr displacement = exportDisplacement(lattice);
    const openvdb::Int32Grid::Ptr materials = exportMaterial(lattice);
    EXPECT_EQ(materials->tree().getValue({23, 5, 12}), 256);
    EXPECT_EQ(displacement->activeVoxelCount(), lattice.activeCount());
    EXPECT_GT(deformed->activeVoxelCount(), 0u);
}

}  // namespace
}  // namespace vitreo::core
