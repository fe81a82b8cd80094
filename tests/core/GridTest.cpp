// OpenVDB round trip: lattice from grids, deformed state back to grids and a .vdb file.
#include <gtest/gtest.h>
#include <openvdb/io/File.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <string>

#include "core/ChainMail.h"
#include "core/Cutting.h"
#include "core/Error.h"
#include "core/GridExport.h"
#include "core/GridImport.h"
#include "tests/core/TestLattices.h"

namespace vitreo::core {
namespace {

openvdb::FloatGrid::Ptr box(int nx, int ny, int nz, float value, double voxelSize = 1.0) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    auto acc = grid->getAccessor();
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
            for (int k = 0; k < nz; ++k) acc.setValue({i, j, k}, value * (1.0f + 0.01f * (i % 3)));
    grid->setTransform(openvdb::math::Transform::createLinearTransform(voxelSize));
    grid->setName("density");
    return grid;
}

MaterialTable limitTable() {
    // A ramp between stiff (density 1) and the test's soft gel (density 0).
    return MaterialTable::linearRamp(Material::isotropic(0.95f, 1.05f, 0.05f),
                                     Material::isotropic(0.8f, 1.2f, 0.2f), 2);
}

TEST(GridImport, BuildsFromVoxelsTilesAndMaterialGrid) {
    auto density = box(10, 9, 8, 0.5f);
    density->tree().addTile(1, openvdb::Coord(64, 0, 0), 0.25f, true);  // 8^3 active tile
    auto material = openvdb::Int32Grid::create(-1);
    material->tree().setValue({2, 3, 4}, 1);
    MaterialTable table = limitTable();
    Lattice l = latticeFromGrid(*density, table, material.get());
    EXPECT_EQ(l.size(), 10u * 9u * 8u + 512u);
    EXPECT_EQ(l.materialIndex(l.find({2, 3, 4})), 1);
    // density 0.5 * 1.02 -> softness 0.49 -> the rigid level of a 2-level ramp
    EXPECT_EQ(l.materialIndex(l.find({2, 3, 5})), 0);
    EXPECT_EQ(l.materialIndex(l.find({70, 1, 1})), 1);  // density 0.25 -> softness 0.75
    EXPECT_FLOAT_EQ(l.density(l.find({64, 0, 0})), 0.25f);
    EXPECT_NE(l.neighbour(l.find({65, 0, 0}), kNegX), Lattice::kNone);

    material->tree().setValue({1, 1, 1}, 7);
    EXPECT_THROW(latticeFromGrid(*density, table, material.get()), ValueError);
    EXPECT_THROW(latticeFromGrid(*openvdb::FloatGrid::create(0.0f), table), ValueError);
}

TEST(GridImport, SparseSphereInLargeBoxDoesNotAllocateDense) {
    auto grid = openvdb::FloatGrid::create(0.0f);
    auto acc = grid->getAccessor();
    const int r = 20;
    for (int i = -r; i <= r; ++i)
        for (int j = -r; j <= r; ++j)
            for (int k = -r; k <= r; ++k)
                if (i * i + j * j + k * k <= r * r) acc.setValue({256 + i, 256 + j, 256 + k}, 1.0f);
    acc.setValue({0, 0, 0}, 1.0f);  // corners make the bounding box 512^3
    acc.setValue({511, 511, 511}, 1.0f);
    Lattice l = latticeFromGrid(*grid, limitTable());
    EXPECT_EQ(l.size(), grid->activeVoxelCount());
    const double perElement = double(l.bytesUsed()) / double(l.size());
    RecordProperty("bytes_per_element", std::to_string(perElement));
    EXPECT_LE(perElement, 64.0);
    EXPECT_LT(l.bytesUsed(), size_t{512} * 512 * 512 / 16);  // far below one byte per box voxel
}

/// Moves all elements by the same whole-voxel offset through a grabbed face.
TEST(GridExport, WholeVoxelTranslationGivesTheShiftedGridExactly) {
    auto density = box(12, 10, 9, 0.7f, 0.5);
    Lattice l = latticeFromGrid(*density, limitTable());
    for (size_t e = 0; e < l.size(); ++e) {
        const Coord3 r = l.restCoord(e);
        l.setPosition(e, {r[0] + 3.0f, r[1] - 2.0f, r[2] + 5.0f});
    }
    auto out = exportDensity(l);
    EXPECT_EQ(out->activeVoxelCount(), density->activeVoxelCount());
    EXPECT_EQ(out->voxelSize(), density->voxelSize());
    auto acc = out->getConstAccessor();
    size_t mismatches = 0;
    for (auto it = density->cbeginValueOn(); it; ++it) {
        const openvdb::Coord c = it.getCoord() + openvdb::Coord(3, -2, 5);
        float v = 0;
        if (!acc.probeValue(c, v) || v != *it) ++mismatches;
    }
    EXPECT_EQ(mismatches, 0u);

    auto disp = exportDisplacement(l);
    EXPECT_EQ(disp->tree().getValue({4, 4, 4}), openvdb::Vec3f(1.5f, -1.0f, 2.5f));  // world
    auto mat = exportMaterial(l);
    EXPECT_EQ(mat->activeVoxelCount(), density->activeVoxelCount());
}

/// Stretches, compresses or shears the block to the material limit through one face, then
/// checks mass and that every voxel centre inside the deformed body got density.
void deformToLimit(int axis, float offset, float expectStretch) {
    const int n[3] = {20, 10, 10};
    auto density = box(n[0], n[1], n[2], 1.0f);
    MaterialTable table;
    table.add(Material::isotropic(0.8f, 1.2f, 0.2f));
    auto material = openvdb::Int32Grid::create(0);
    material->tree().topologyUnion(density->tree());
    Lattice l = latticeFromGrid(*density, table, material.get());
    std::vector<Sponsor> face;
    for (int j = 0; j < n[1]; ++j) {
        for (int k = 0; k < n[2]; ++k) {
            Sponsor s{static_cast<uint32_t>(l.find({n[0] - 1, j, k})),
                      {float(n[0] - 1), float(j), float(k)}};
            s.target[axis] += offset;
            face.push_back(s);
        }
    }
    solve(l, face);
    ASSERT_EQ(checkLinks(l).violated, 0u);
    // The solve spread the deformation uniformly: the limit is reached on every link.
    const int32_t a = l.find({3, 4, 4}), b = l.find({4, 4, 4});
    // Up to the solve's grid: each half limit lies at most one step inside (see solveGrid).
    EXPECT_NEAR(l.position(b)[axis] - l.position(a)[axis], expectStretch,
                2 * solveGrid(l, face) + 1e-6f);

    const double restMass = gridMass(*density);
    const auto raw = exportDensity(l, {.conserveMass = false});
    const auto conserved = exportDensity(l);
    const double rawError = std::fabs(gridMass(*raw) - restMass) / restMass;
    ::testing::Test::RecordProperty("raw_mass_error", std::to_string(rawError));
    EXPECT_LT(rawError, 0.01) << "axis " << axis << " offset " << offset;
    EXPECT_NEAR(gridMass(*conserved), restMass, 1e-5 * restMass);

    // No holes: every voxel centre strictly inside the deformed element hull has density.
    auto acc = conserved->getConstAccessor();
    size_t holes = 0, inside = 0;
    for (size_t e = 0; e < l.size(); ++e) {
        const Coord3 r = l.restCoord(e);
        if (r[0] == n[0] - 1 || r[1] == n[1] - 1 || r[2] == n[2] - 1) continue;
        // The cell spanned by e and its +x, +y, +z neighbours; sample its centre's voxel.
        const Vec3f p = l.position(e);
        const Vec3f q = l.position(l.find({r[0] + 1, r[1] + 1, r[2] + 1}));
        const openvdb::Coord c(int(std::lround(0.5f * (p[0] + q[0]))),
                               int(std::lround(0.5f * (p[1] + q[1]))),
                               int(std::lround(0.5f * (p[2] + q[2]))));
        ++inside;
        float v = 0;
        if (!acc.probeValue(c, v) || !(v > 0.5f)) ++holes;
    }
    EXPECT_GT(inside, 1000u);
    EXPECT_EQ(holes, 0u) << "axis " << axis << " offset " << offset;
}

TEST(GridExport, StretchToLimitKeepsMassAndHasNoHoles) {
    deformToLimit(0, 0.2f * 19, 1.2f);
}
TEST(GridExport, CompressToLimitKeepsMassAndHasNoHoles) {
    deformToLimit(0, -0.2f * 19, 0.8f);
}
TEST(GridExport, ShearToLimitKeepsMassAndHasNoHoles) {
    deformToLimit(1, 0.2f * 19, 0.2f);
}

// Cells at rest are written without inverting them, and each block's corners are computed
// once: the density must be the same bytes as the full rasterisation, with a grab deforming
// part of a large block (the rest untouched), at positive and at negative coordinates (blocks
// of 8 on both sides of the origin).
TEST(GridExport, FastPathsGiveTheSameBytes) {
    for (const openvdb::Coord shift : {openvdb::Coord(0), openvdb::Coord(-21, -9, -30)}) {
        SCOPED_TRACE(shift.asVec3i().str());
        auto density = openvdb::FloatGrid::create(0.0f);
        auto acc = density->getAccessor();
        for (int i = 0; i < 40; ++i)
            for (int j = 0; j < 24; ++j)
                for (int k = 0; k < 24; ++k)
                    acc.setValue(shift.offsetBy(i, j, k), 1.0f + 0.01f * float(i % 3));
        Lattice l = latticeFromGrid(*density, limitTable(), nullptr);
        const openvdb::Coord g = shift.offsetBy(8, 12, 12);
        const uint32_t grabbed = static_cast<uint32_t>(l.find({g.x(), g.y(), g.z()}));
        solve(l, std::vector<Sponsor>{
                     {grabbed, {float(g.x()) + 0.6f, float(g.y()) + 0.3f, float(g.z()) - 0.2f}}});
        for (const bool conserve : {false, true}) {
            const auto full =
                exportDensity(l, {.conserveMass = conserve, .fastPaths = false, .denseBox = false});
            for (const bool fastPaths : {false, true})
                for (const bool denseBox : {false, true}) {
                    const auto fast = exportDensity(
                        l,
                        {.conserveMass = conserve, .fastPaths = fastPaths, .denseBox = denseBox});
                    ASSERT_EQ(fast->activeVoxelCount(), full->activeVoxelCount());
                    EXPECT_EQ(fast->tree().leafCount(), full->tree().leafCount());
                    auto fullAcc = full->getConstAccessor();
                    std::size_t differ = 0;
                    for (auto it = fast->cbeginValueOn(); it; ++it) {
                        float v = 0;
                        if (!fullAcc.probeValue(it.getCoord(), v) || v != *it) ++differ;
                    }
                    EXPECT_EQ(differ, 0u) << "conserveMass " << conserve << " fastPaths "
                                          << fastPaths << " denseBox " << denseBox;
                }
        }
        // Some of the block moved, most did not: both paths were exercised.
        std::size_t moved = 0;
        for (size_t e = 0; e < l.size(); ++e) {
            const Coord3 r = l.restCoord(e);
            const Vec3f p = l.position(e);
            moved += (p[0] != float(r[0]) || p[1] != float(r[1]) || p[2] != float(r[2])) ? 1 : 0;
        }
        EXPECT_GT(moved, 10u);
        EXPECT_LT(moved, l.size() / 2);
    }
}

// The exporter that recomputes only the blocks near what changed gives, frame after frame,
// the bytes a full export gives: moves here and there, a cut, a move back to rest.
TEST(GridExport, ExporterRecomputesOnlyWhatChangedWithTheSameBytes) {
    auto density = openvdb::FloatGrid::create(0.0f);
    auto acc = density->getAccessor();
    for (int i = 0; i < 48; ++i)
        for (int j = 0; j < 24; ++j)
            for (int k = 0; k < 24; ++k) acc.setValue({i, j, k}, 1.0f + 0.01f * float(j % 5));
    Lattice l = latticeFromGrid(*density, limitTable(), nullptr);
    DensityExporter exporter;
    auto same = [&](const char* step) {
        const auto incremental = exporter.exportDensity(l);
        const auto full = exportDensity(l);
        ASSERT_EQ(incremental->activeVoxelCount(), full->activeVoxelCount()) << step;
        EXPECT_EQ(incremental->tree().leafCount(), full->tree().leafCount()) << step;
        auto fullAcc = full->getConstAccessor();
        std::size_t differ = 0;
        for (auto it = incremental->cbeginValueOn(); it; ++it) {
            float v = 0;
            if (!fullAcc.probeValue(it.getCoord(), v) || v != *it) ++differ;
        }
        EXPECT_EQ(differ, 0u) << step;
    };
    same("rest");
    EXPECT_EQ(exporter.lastBlocksComputed(), l.blocks().size());
    auto grab = [&](Coord3 at, Vec3f by) {
        const uint32_t e = static_cast<uint32_t>(l.find(at));
        const Vec3f p = l.position(e);
        solve(l, std::vector<Sponsor>{{e, {p[0] + by[0], p[1] + by[1], p[2] + by[2]}}});
    };
    grab({6, 12, 12}, {0.7f, 0.2f, -0.3f});
    same("a grab at one end");
    EXPECT_LT(exporter.lastBlocksComputed(), l.blocks().size());
    grab({40, 6, 6}, {-0.5f, 0.4f, 0.6f});
    same("a grab at the other end");
    cutSphere(l, {20.0f, 12.0f, 12.0f}, 2.5f);
    same("a cut");
    l.resetPositions();
    same("back to rest");
    EXPECT_EQ(exporter.exportDensity(l)->activeVoxelCount(), exportDensity(l)->activeVoxelCount());
    EXPECT_EQ(exporter.lastBlocksComputed(), 0u);
}

TEST(GridExport, WritesAVdbFileWithThreeGrids) {
    openvdb::initialize();
    auto density = box(6, 5, 4, 1.0f, 0.1);
    Lattice l = latticeFromGrid(*density, limitTable());
    const Sponsor grab{static_cast<uint32_t>(l.find({5, 2, 2})), {6.0f, 2.5f, 2.0f}};
    solve(l, std::span(&grab, 1));
    const std::filesystem::path dir = std::filesystem::path(VITREO_BINARY_DIR) / "test-output";
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "core_deformed.vdb").string();
    writeVdb(l, path);
    openvdb::io::File file(path);
    file.open();
    auto grids = file.getGrids();
    file.close();
    ASSERT_EQ(grids->size(), 3u);
    EXPECT_EQ((*grids)[0]->getName(), "density");
    EXPECT_EQ((*grids)[1]->getName(), "displacement");
    EXPECT_EQ((*grids)[2]->getName(), "material");
    auto disp = openvdb::gridPtrCast<openvdb::Vec3fGrid>((*grids)[1]);
    ASSERT_TRUE(disp);
    EXPECT_NEAR(disp->tree().getValue({5, 2, 2}).x(), 0.1f, 1e-6f);
    EXPECT_THROW(writeVdb(l, "/nonexistent-dir/x.vdb"), IoError);
}

/// The message of what `fn` throws as E, or "" (a failure) when it throws nothing.
template <class E, class Fn>
std::string messageOf(Fn&& fn) {
    try {
        fn();
    } catch (const E& e) {
        return e.what();
    }
    ADD_FAILURE() << "nothing thrown";
    return "";
}

// OpenVDB reports a file it cannot write with its own exception (openvdb::IoError); core
// translates it into the family's IoError, which names the file.
TEST(GridExport, UnwritableFileThrowsIoErrorNamingIt) {
    openvdb::initialize();
    Lattice l = latticeFromGrid(*box(4, 4, 4, 1.0f), limitTable());
    const std::string missingFolder = "/nonexistent-dir/x.vdb";
    EXPECT_NE(messageOf<IoError>([&] { writeVdb(l, missingFolder); }).find(missingFolder),
              std::string::npos);
    // A folder where the file should be.
    const std::filesystem::path dir = std::filesystem::path(VITREO_BINARY_DIR) / "test-output";
    std::filesystem::create_directories(dir);
    EXPECT_NE(messageOf<IoError>([&] { writeVdb(l, dir.string()); }).find(dir.string()),
              std::string::npos);
}

// Lattice::fromBlocks takes any finite matrix; OpenVDB's transform (openvdb::ArithmeticError)
// wants an invertible affine one. The exports throw ValueError for the others, and writeVdb
// writes nothing.
TEST(GridExport, TransformThatIsNotAnInvertibleAffineMapThrowsValueError) {
    VoxelBlock block;
    block.mask[0] = 0b11;               // voxels (0, 0, 0) and (0, 0, 1)
    std::array<double, 16> singular{};  // no linear part
    singular[15] = 1;
    std::array<double, 16> projective{1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    const std::filesystem::path dir = std::filesystem::path(VITREO_BINARY_DIR) / "test-output";
    std::filesystem::create_directories(dir);
    const std::filesystem::path path = dir / "core_bad_transform.vdb";
    for (const auto& m : {singular, projective}) {
        std::filesystem::remove(path);
        const Lattice l = Lattice::fromBlocks({block}, {1.0f, 1.0f}, {0, 0}, limitTable(), m);
        EXPECT_NE(messageOf<ValueError>([&] { transformOf(l); }).find("affine"), std::string::npos);
        EXPECT_THROW(exportDensity(l), ValueError);
        EXPECT_THROW(exportDisplacement(l), ValueError);
        EXPECT_THROW(exportMaterial(l), ValueError);
        EXPECT_THROW(writeVdb(l, path.string()), ValueError);
        EXPECT_FALSE(std::filesystem::exists(path));
    }
}

// A density grid whose transform is not linear (a frustum) is refused, by name, before any
// voxel is read.
TEST(GridImport, NonLinearTransformThrowsValueErrorNamingTheGrid) {
    auto density = box(4, 4, 4, 0.5f);
    density->setTransform(openvdb::math::Transform::createFrustumTransform(
        openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(8)), 0.5, 4.0));
    ASSERT_FALSE(density->transform().isLinear());
    const std::string what =
        messageOf<ValueError>([&] { latticeFromGrid(*density, limitTable()); });
    EXPECT_NE(what.find("'density'"), std::string::npos) << what;
    EXPECT_NE(what.find("non-linear"), std::string::npos) << what;
}

}  // namespace
}  // namespace vitreo::core
