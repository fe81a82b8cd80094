// Lattice construction: neighbours, the 2D case, memory, bad input.
#include "core/Lattice.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/Error.h"
#include "tests/core/TestLattices.h"

namespace vitreo::core {
namespace {

using test::makeLattice;

TEST(Lattice, BoxHasFaceNeighbours) {
    const MaterialTable table = test::softAndStiff();
    Lattice l = makeLattice(9, 10, 11, table, [](int i, int, int) { return uint16_t(i % 2); });
    ASSERT_EQ(l.size(), 9u * 10u * 11u);
    size_t links = 0;
    for (size_t e = 0; e < l.size(); ++e) {
        const Coord3 r = l.restCoord(e);
        EXPECT_EQ(l.find(r), static_cast<int32_t>(e));
        EXPECT_EQ(l.materialIndex(e), r[0] % 2);
        EXPECT_EQ(l.position(e), (Vec3f{float(r[0]), float(r[1]), float(r[2])}));
        for (int d = 0; d < kDirections; ++d) {
            const int32_t n = l.neighbour(e, d);
            if (n == Lattice::kNone) continue;
            ++links;
            Coord3 expected = r;
            expected[axisOf(d)] += (d & 1) ? -1 : 1;
            EXPECT_EQ(l.restCoord(n), expected);
        }
    }
    // Links counted from both sides.
    EXPECT_EQ(links, 2u * (8 * 10 * 11 + 9 * 9 * 11 + 9 * 10 * 10));
    EXPECT_EQ(l.find({-1, 0, 0}), Lattice::kNone);
    EXPECT_EQ(l.find({100, 100, 100}), Lattice::kNone);
}

TEST(Lattice, NegativeCoordinatesAndHoles) {
    const MaterialTable table = test::softAndStiff();
    std::vector<VoxelBlock> blocks(2);
    blocks[0].origin = {-8, -8, -8};
    blocks[0].mask[7] = uint64_t{1} << 63;  // (-1, -1, -1)
    blocks[1].origin = {0, 0, 0};
    blocks[1].mask[0] = 1;  // (0, 0, 0)
    blocks[1].mask[1] = 1;  // (1, 0, 0)
    Lattice l = Lattice::fromBlocks(blocks, {1, 1, 1}, {0, 0, 0}, table,
                                    {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
    EXPECT_EQ(l.restCoord(0), (Coord3{-1, -1, -1}));
    EXPECT_EQ(l.find({1, 0, 0}), 2);
    EXPECT_EQ(l.neighbour(1, kPosX), 2);
    EXPECT_EQ(l.neighbour(1, kNegX), Lattice::kNone);  // (-1, 0, 0) is not active
    for (int d = 0; d < kDirections; ++d) EXPECT_EQ(l.neighbour(0, d), Lattice::kNone);
}

TEST(Lattice, ImageIsTheTwoDimensionalCase) {
    std::vector<float> gray(13 * 7);
    for (size_t p = 0; p < gray.size(); ++p) gray[p] = float(p % 13) / 12.0f;
    const MaterialTable ramp = MaterialTable::linearRamp(Material::rigid(), Material{}, 13);
    Lattice l = Lattice::fromImage(gray, 13, 7, ramp);
    ASSERT_EQ(l.size(), 91u);
    for (size_t e = 0; e < l.size(); ++e) {
        const Coord3 r = l.restCoord(e);
        EXPECT_EQ(r[2], 0);
        EXPECT_EQ(l.neighbour(e, kPosZ), Lattice::kNone);
        EXPECT_EQ(l.neighbour(e, kNegZ), Lattice::kNone);
        EXPECT_FLOAT_EQ(l.density(e), gray[r[1] * 13 + r[0]]);
        EXPECT_EQ(l.materialIndex(e), r[0]);  // white (1) is soft: the last ramp level
    }
    const int32_t mid = l.find({6, 3, 0});
    for (int d = 0; d < 4; ++d) EXPECT_NE(l.neighbour(mid, d), Lattice::kNone);

    EXPECT_THROW(Lattice::fromImage({}, 0, 0, ramp), ValueError);
    EXPECT_THROW(Lattice::fromImage(gray, 13, 8, ramp), ValueError);
    gray[5] = NAN;
    EXPECT_THROW(Lattice::fromImage(gray, 13, 7, ramp), ValueError);
    EXPECT_THROW(Lattice::fromImage(std::vector<float>(4, 0.5f), 2, 2, MaterialTable{}),
                 ValueError);
}

TEST(Lattice, BadBlocksAreRejected) {
    const MaterialTable table = test::softAndStiff();
    const std::array<double, 16> id{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    EXPECT_THROW(Lattice::fromBlocks({}, {}, {}, table, id), ValueError);
    std::vector<VoxelBlock> one(1);
    one[0].mask[0] = 3;
    EXPECT_THROW(Lattice::fromBlocks(one, {1}, {0}, table, id), ValueError);  // count mismatch
    EXPECT_THROW(Lattice::fromBlocks(one, {1, NAN}, {0, 0}, table, id), ValueError);
    EXPECT_THROW(Lattice::fromBlocks(one, {1, 1}, {0, 9}, table, id), ValueError);
    std::vector<VoxelBlock> misaligned = one;
    misaligned[0].origin = {3, 0, 0};
    EXPECT_THROW(Lattice::fromBlocks(misaligned, {1, 1}, {0, 0}, table, id), ValueError);
    std::vector<VoxelBlock> twice{one[0], one[0]};
    EXPECT_THROW(Lattice::fromBlocks(twice, {1, 1, 1, 1}, {0, 0, 0, 0}, table, id), ValueError);
}

TEST(Lattice, MemoryPerElementIsSmall) {
    Lattice l =
        makeLattice(32, 32, 32, test::softAndStiff(), [](int, int, int) { return uint16_t{0}; });
    const double perElement = double(l.bytesUsed()) / double(l.size());
    RecordProperty("bytes_per_element", std::to_string(perElement));
    EXPECT_LE(perElement, 64.0);
}

}  // namespace
}  // namespace vitreo::core
