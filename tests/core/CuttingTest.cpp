// Cutting: removed elements lose their links, the rest stays a valid lattice.
#include "core/Cutting.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/ChainMail.h"
#include "core/Error.h"
#include "tests/core/TestLattices.h"

namespace vitreo::core {
namespace {

using test::makeLattice;

void expectConsistent(const Lattice& l) {
    size_t removed = 0;
    for (size_t e = 0; e < l.size(); ++e) {
        if (l.removed(e)) {
            ++removed;
            for (int d = 0; d < kDirections; ++d) EXPECT_EQ(l.neighbour(e, d), Lattice::kNone);
            continue;
        }
        for (int d = 0; d < kDirections; ++d) {
            const int32_t n = l.neighbour(e, d);
            if (n == Lattice::kNone) continue;
            ASSERT_FALSE(l.removed(n)) << e << " links to removed " << n;
            EXPECT_EQ(l.neighbour(n, opposite(d)), static_cast<int32_t>(e));
        }
    }
    EXPECT_EQ(l.activeCount(), l.size() - removed);
}

TEST(Cutting, SphereOutOfABlockThenExactSolves) {
    const MaterialTable table = test::softAndStiff();
    Lattice l = makeLattice(20, 20, 20, table, [](int i, int, int) { return uint16_t{i > 14}; });
    const size_t removed = cutSphere(l, {10.0f, 10.0f, 10.0f}, 4.5f);
    size_t expected = 0;
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j)
            for (int k = 0; k < 20; ++k)
                expected +=
                    (i - 10) * (i - 10) + (j - 10) * (j - 10) + (k - 10) * (k - 10) <= 20.25f;
    EXPECT_EQ(removed, expected);
    EXPECT_EQ(l.find({10, 10, 10}), Lattice::kNone);
    expectConsistent(l);

    const std::vector<float> before = test::snapshot(l);
    std::vector<Sponsor> face;
    for (int j = 0; j < 20; ++j)
        for (int k = 0; k < 20; ++k)
            face.push_back({static_cast<uint32_t>(l.find({0, j, k})), {6.0f, j + 3.0f, k - 2.0f}});
    const SolveStats s = solve(l, face);
    const LinkCheck check = checkLinks(l);
    EXPECT_EQ(check.violated, 0u);
    EXPECT_GT(s.elementsTouched, 1000u);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(s.maxMovesPerElement[c], 1u);
    // Removed elements were not moved.
    for (size_t e = 0; e < l.size(); ++e) {
        if (!l.removed(e)) continue;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(l.positions(c)[e], before[c * l.size() + e]);
    }
    // Cutting again in the deformed state uses current positions.
    const size_t second = cutCapsule(l, {0.0f, 0.0f, 0.0f}, {30.0f, 0.0f, 0.0f}, 2.0f);
    EXPECT_EQ(second, elementsInCapsule(l, {0, 0, 0}, {30, 0, 0}, 2.0f).size() + second);
    EXPECT_GT(second, 0u);
    expectConsistent(l);
    EXPECT_EQ(checkLinks(l).violated, 0u);
}

TEST(Cutting, CapsuleAndExplicitSets) {
    Lattice l =
        makeLattice(16, 8, 8, test::softAndStiff(), [](int, int, int) { return uint16_t{0}; });
    const size_t n = cutCapsule(l, {2.0f, 4.0f, 4.0f}, {13.0f, 4.0f, 4.0f}, 1.0f);
    // Segment of 12 voxel centres on the axis, each with its 4 face neighbours (radius 1),
    // plus the two caps' axial neighbours (1, 4, 4) and (14, 4, 4).
    EXPECT_EQ(n, 12u * 5u + 2u);
    expectConsistent(l);
    const std::vector<uint32_t> set{0, 1, 2, 1};
    EXPECT_EQ(cutElements(l, set), 3u);
    expectConsistent(l);
    const uint32_t bad = static_cast<uint32_t>(l.size());
    const size_t active = l.activeCount();
    const std::vector<uint32_t> mixed{5, bad};
    EXPECT_THROW(cutElements(l, mixed), ValueError);
    EXPECT_EQ(l.activeCount(), active);  // nothing half-removed
    EXPECT_THROW(cutSphere(l, {NAN, 0, 0}, 1.0f), ValueError);
    EXPECT_THROW(cutSphere(l, {0, 0, 0}, -1.0f), ValueError);
    EXPECT_EQ(l.activeCount(), active);
}

}  // namespace
}  // namespace vitreo::core
