// Elastic relaxation (Gibson 1997): energy never increases, pinned elements hold, no sweep bias.
#include "core/Relaxation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/ChainMail.h"
#include "core/Error.h"
#include "tests/core/TestLattices.h"

namespace vitreo::core {
namespace {

using test::makeLattice;

MaterialTable gel() {
    Material soft = Material::isotropic(0.7f, 1.4f, 0.3f);
    soft.eqMinDist = {0.95f, 0.95f, 0.95f};
    soft.eqMaxDist = {1.05f, 1.05f, 1.05f};
    soft.eqMaxShear = {0.05f, 0.05f, 0.05f};
    Material stiff = Material::isotropic(0.97f, 1.03f, 0.03f);
    stiff.eqMinDist = {1.0f, 1.0f, 1.0f};
    stiff.eqMaxDist = {1.0f, 1.0f, 1.0f};
    stiff.eqMaxShear = {0.0f, 0.0f, 0.0f};
    MaterialTable t;
    t.add(soft);
    t.add(stiff);
    return t;
}

Lattice deformedBlock() {
    Lattice l = makeLattice(14, 12, 10, gel(), [](int i, int j, int k) {
        return uint16_t{(i - 7) * (i - 7) + (j - 6) * (j - 6) + (k - 5) * (k - 5) <= 6};
    });
    const Sponsor grab{static_cast<uint32_t>(l.find({13, 6, 5})), {19.0f, 9.0f, 3.0f}};
    solve(l, std::span(&grab, 1));
    return l;
}

TEST(Relaxation, EnergyNeverIncreasesAndPinnedElementsHold) {
    Lattice l = deformedBlock();
    // Hold the face at x = 0 and the grabbed element.
    std::vector<uint32_t> held{static_cast<uint32_t>(l.find({13, 6, 5}))};
    const uint32_t pin = static_cast<uint32_t>(l.find({0, 3, 3}));
    l.setPinned(pin, true);
    const Vec3f pinAt = l.position(pin);
    const Vec3f grabAt = l.position(held[0]);
    double energy = elasticEnergy(l);
    ASSERT_GT(energy, 1.0);
    const double start = energy;
    for (int sweep = 0; sweep < 60; ++sweep) {
        const RelaxStats s = relax(l, {.iterations = 1}, held);
        EXPECT_NEAR(s.energyBefore, energy, 1e-6 * energy + 1e-9);
        EXPECT_LE(s.energyAfter, energy * (1 + 1e-7) + 1e-9) << "sweep " << sweep;
        energy = s.energyAfter;
    }
    EXPECT_LT(energy, 0.5 * start);
    EXPECT_EQ(l.position(pin), pinAt);
    EXPECT_EQ(l.position(held[0]), grabAt);
}

TEST(Relaxation, KeepsEveryHardLimitThatTheSolveEstablished) {
    // A stiff inclusion in soft gel, grabbed hard: after the Enhanced solve no link is
    // violated; relaxation toward equilibrium must not violate any either.
    Lattice l = deformedBlock();
    ASSERT_EQ(checkLinks(l).violated, 0u);
    std::vector<uint32_t> held{static_cast<uint32_t>(l.find({13, 6, 5}))};
    const double before = elasticEnergy(l);
    for (int sweep = 0; sweep < 20; ++sweep) {
        relax(l, {.iterations = 1}, held);
        const LinkCheck check = checkLinks(l);
        ASSERT_EQ(check.violated, 0u) << "sweep " << sweep << ", excess " << check.maxExcess;
    }
    EXPECT_LT(elasticEnergy(l), before);
}

TEST(Relaxation, ReleasedLatticeReturnsTowardRest) {
    Lattice l = deformedBlock();
    const double start = elasticEnergy(l);
    // Nothing is held. Relaxation keeps every hard limit (a move that would push a link past
    // one is rejected), so the stiff inclusion, whose links sit at their hard limits after the
    // grab, can only creep back: 200 sweeps still remove over 90 % of the energy, and break
    // no link.
    relax(l, {.iterations = 200});
    EXPECT_LT(elasticEnergy(l), 0.1 * start);
    EXPECT_EQ(checkLinks(l).violated, 0u);
}

// A chain squeezed symmetrically about its centre must relax symmetrically: an in-place
// scan-order sweep would push the left half further than the right.
TEST(Relaxation, NoDirectionalBias) {
    Lattice l = makeLattice(21, 1, 1, gel(), [](int, int, int) { return uint16_t{0}; });
    for (int i = 0; i < 21; ++i) {
        const float x = 10.0f + (i - 10) * 0.75f;  // compressed to 0.75, inside [0.7, 1.4]
        l.setPosition(l.find({i, 0, 0}), {x, 0.0f, 0.0f});
    }
    // Each of the 20 links lies 0.2 below its equilibrium interval [0.95, 1.05]: 0.8 voxel^2.
    const double before = elasticEnergy(l);
    ASSERT_NEAR(before, 0.8, 1e-5);
    relax(l, {.iterations = 7});
    // Symmetry alone holds for a relax() that moves nothing: the chain must also have moved
    // toward equilibrium by what the sweeps of core/Relaxation.h give, worked by hand. Inside,
    // the pushes from both sides cancel; an end element has one link and moves out by
    // step * excess = 0.5 * 0.2 in the first sweep, and the wave spreads inward: after seven
    // sweeps each end has moved out 0.2933 voxel and the energy is down to 0.6326 voxel^2.
    const float leftEnd = l.position(l.find({0, 0, 0}))[0];
    const float rightEnd = l.position(l.find({20, 0, 0}))[0];
    EXPECT_NEAR(2.5f - leftEnd, 0.2933f, 1e-4f);
    EXPECT_NEAR(rightEnd - 17.5f, 0.2933f, 1e-4f);
    EXPECT_NEAR(elasticEnergy(l), 0.6326, 1e-4);
    for (int i = 0; i <= 10; ++i) {
        const float left = 10.0f - l.position(l.find({10 - i, 0, 0}))[0];
        const float right = l.position(l.find({10 + i, 0, 0}))[0] - 10.0f;
        EXPECT_NEAR(left, right, 1e-5f) << i;
    }
    EXPECT_FLOAT_EQ(l.position(l.find({10, 0, 0}))[0], 10.0f);
}

TEST(Relaxation, ParallelEqualsSerialAndBadInputThrows) {
    Lattice a = deformedBlock();
    Lattice b = deformedBlock();
    relax(a, {.iterations = 5, .parallel = true});
    relax(b, {.iterations = 5, .parallel = false});
    EXPECT_EQ(test::snapshot(a), test::snapshot(b));
    const auto before = test::snapshot(a);
    EXPECT_THROW(relax(a, {.iterations = 1, .step = 1.5f}), ValueError);
    EXPECT_THROW(relax(a, {.iterations = 1, .step = NAN}), ValueError);
    const uint32_t bad = static_cast<uint32_t>(a.size());
    EXPECT_THROW(relax(a, {}, std::span(&bad, 1)), ValueError);
    EXPECT_EQ(test::snapshot(a), before);
}

// Sweeps over candidates only (the displaced elements and a ring of neighbours per sweep, as
// the simulation loop passes them) give the same bytes as sweeps over every element, and an
// element pushed against a surface slides along it but never moves into it.
TEST(Relaxation, CandidatesGiveTheSameBytesAndSlidingHoldsTheNormal) {
    auto longBar = [] {
        Lattice l = makeLattice(60, 12, 10, gel(), [](int, int, int) { return uint16_t{0}; });
        const Sponsor grab{static_cast<uint32_t>(l.find({13, 6, 5})), {15.0f, 7.0f, 5.0f}};
        solve(l, std::span(&grab, 1));
        return l;
    };
    Lattice full = longBar();
    Lattice some = longBar();
    constexpr int kSweeps = 3;
    std::vector<uint8_t> mark(some.size(), 0);
    std::vector<uint32_t> ring;
    some.forEachElement([&](size_t e, const Coord3& r) {
        const Vec3f p = some.position(e);
        if (p[0] != float(r[0]) || p[1] != float(r[1]) || p[2] != float(r[2])) {
            mark[e] = 1;
            ring.push_back(uint32_t(e));
        }
    });
    ASSERT_FALSE(ring.empty());
    for (int s = 0; s < kSweeps; ++s) {
        std::vector<uint32_t> next;
        for (const uint32_t e : ring)
            for (int d = 0; d < kDirections; ++d) {
                const int32_t n = some.neighbour(e, d);
                if (n >= 0 && !mark[size_t(n)]) {
                    mark[size_t(n)] = 1;
                    next.push_back(uint32_t(n));
                }
            }
        ring.swap(next);
    }
    std::vector<uint32_t> candidates;
    for (size_t e = 0; e < mark.size(); ++e)
        if (mark[e]) candidates.push_back(uint32_t(e));
    ASSERT_LT(candidates.size(), some.size());
    const uint32_t grabbed = static_cast<uint32_t>(full.find({13, 6, 5}));
    relax(full, {.iterations = kSweeps, .candidates = {}}, std::span(&grabbed, 1));
    relax(some, {.iterations = kSweeps, .candidates = candidates}, std::span(&grabbed, 1));
    EXPECT_EQ(test::snapshot(full), test::snapshot(some));

    // Sliding: the grabbed element against a surface with outward normal +x may move along y
    // and z and away (+x), never toward -x.
    Lattice slide = longBar();
    const Vec3f at = slide.position(grabbed);
    const SlidingContact contact{grabbed, {1.0f, 0.0f, 0.0f}};
    relax(slide, {.iterations = 20, .candidates = {}}, {}, std::span(&contact, 1));
    const Vec3f after = slide.position(grabbed);
    EXPECT_GE(after[0], at[0]);
    EXPECT_NE(after, at) << "the contact element did not slide at all";
}

}  // namespace
}  // namespace vitreo::core
