// Tearing: two sponsors that pull a bar apart further than its links stretch force links past
// their limits; those past the tear margin break, on both sides, and every link left holds.
#include "core/Tearing.h"

#include <gtest/gtest.h>

#include <tuple>

#include "core/ChainMail.h"
#include "core/Error.h"
#include "core/GridExport.h"
#include "tests/core/TestLattices.h"

namespace vitreo::core {
namespace {

using test::makeLattice;

MaterialTable table(float tearStretch, float tearCompress = 0.0f) {
    Material m = Material::isotropic(0.8f, 1.2f, 0.2f);
    m.eqMinDist = m.eqMaxDist = {1.0f, 1.0f, 1.0f};
    m.eqMaxShear = {0.0f, 0.0f, 0.0f};
    m.tearStretch = {tearStretch, tearStretch, tearStretch};
    m.tearCompress = {tearCompress, tearCompress, tearCompress};
    MaterialTable t;
    t.add(m);
    return t;
}

// A 10-element bar along x, its ends pulled 4 voxels apart beyond what 9 links stretch (1.8):
// the solve leaves the conflict on some link.
// `by` < 0 pushes the ends together past what 9 links compress (1.8) instead.
Lattice pulledBar(float tearStretch, float tearCompress = 0.0f, float by = 2.0f) {
    Lattice l = makeLattice(10, 1, 1, table(tearStretch, tearCompress),
                            [](int, int, int) { return uint16_t{0}; });
    const Sponsor ends[2] = {{uint32_t(l.find({0, 0, 0})), {-by, 0.0f, 0.0f}},
                             {uint32_t(l.find({9, 0, 0})), {9.0f + by, 0.0f, 0.0f}}};
    solve(l, ends);
    return l;
}

TEST(Tearing, ForcedLinksBreakAndTheRestHold) {
    Lattice l = pulledBar(0.0f);
    ASSERT_GT(checkLinks(l).violated, 0u);
    const std::vector<ViolatedLink> violated = violatedLinks(l);
    ASSERT_FALSE(violated.empty());
    for (const ViolatedLink& v : violated) {
        EXPECT_TRUE(v.pastTear);
        EXPECT_EQ(v.dir, kPosX);
    }
    // Only the links of given elements: the same links when those are all of them.
    std::vector<uint32_t> all(l.size());
    for (uint32_t e = 0; e < all.size(); ++e) all[e] = e;
    EXPECT_EQ(violatedLinks(l, 1e-4f, all).size(), violated.size());

    EXPECT_EQ(tearLinks(l, violated), violated.size());
    EXPECT_EQ(l.tornLinks(), violated.size());
    EXPECT_EQ(checkLinks(l).violated, 0u);
    for (const ViolatedLink& v : violated) {
        EXPECT_EQ(l.neighbour(v.element, v.dir), Lattice::kNone);
        EXPECT_TRUE(l.tornMask(v.element) & (1u << kPosX));
    }
    // Tearing again changes nothing.
    EXPECT_EQ(tearLinks(l, violated), 0u);
    // The torn grid marks both ends of each torn link.
    const openvdb::Int32Grid::Ptr torn = exportTorn(l);
    EXPECT_EQ(torn->activeVoxelCount(), openvdb::Index64(2 * violated.size()));
    auto acc = torn->getConstAccessor();
    for (const ViolatedLink& v : violated) {
        const Coord3 a = l.restCoord(v.element);
        EXPECT_EQ(acc.getValue(openvdb::Coord(a[0], a[1], a[2])), 1 << kPosX);
        EXPECT_EQ(acc.getValue(openvdb::Coord(a[0] + 1, a[1], a[2])), 1 << kNegX);
    }
}

TEST(Tearing, AMarginBeyondTheExcessKeepsTheLink) {
    Lattice l = pulledBar(10.0f);
    const std::vector<ViolatedLink> violated = violatedLinks(l);
    ASSERT_FALSE(violated.empty());
    for (const ViolatedLink& v : violated) EXPECT_FALSE(v.pastTear);
    // Stretch and compression have margins of their own.
    for (const auto& [stretch, compress, by, kept] :
         {std::tuple{0.0f, 10.0f, 2.0f, false}, std::tuple{0.0f, 10.0f, -1.0f, true},
          std::tuple{10.0f, 0.0f, -1.0f, false}}) {
        const Lattice bar = pulledBar(stretch, compress, by);
        const std::vector<ViolatedLink> forced = violatedLinks(bar);
        ASSERT_FALSE(forced.empty()) << by;
        for (const ViolatedLink& v : forced) EXPECT_EQ(v.pastTear, !kept) << stretch << " " << by;
    }
    Material bad = Material::isotropic(0.8f, 1.2f, 0.2f);
    bad.tearShear = {-1.0f, 0.0f, 0.0f};
    EXPECT_THROW(bad.validate(), ValueError);
}

}  // namespace
}  // namespace vitreo::core
