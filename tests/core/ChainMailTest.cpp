// Enhanced and Classic ChainMail against closed-form answers.
#include "core/ChainMail.h"
#include "core/Hash.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <cstring>

#include "core/Error.h"
#include "core/Relaxation.h"
#include "core/impl/SplitCut.h"
#include "tests/core/TestLattices.h"

namespace vitreo::core {
namespace {

using test::makeLattice;
using test::maxDifference;
using test::snapshot;

MaterialTable single(const Material& m) {
    MaterialTable t;
    t.add(m);
    return t;
}

// A 5-element chain along x, maxDx = 1.5 (paper Fig. 2): element #1 is pulled left and the
// others follow as soon as their link to the previous one exceeds maxDx.
TEST(ChainMail, Fig2ChainPulledAtOneEnd) {
    for (Order order : {Order::Enhanced, Order::EnhancedHeap, Order::Classic}) {
        Lattice chain = makeLattice(5, 1, 1, single(Material::isotropic(0.5f, 1.5f, 0.5f)),
                                    [](int, int, int) { return uint16_t{0}; });
        const int32_t first = chain.find({0, 0, 0});
        const Sponsor grab{static_cast<uint32_t>(first), {-2.0f, 0.0f, 0.0f}};
        const SolveStats stats = solve(chain, std::span(&grab, 1), {.order = order});
        // Deformation left to pass on shrinks by (2 - 1.5) per link until it is used up.
        const float expected[5] = {-2.0f, -0.5f, 1.0f, 2.5f, 4.0f};
        for (int i = 0; i < 5; ++i) {
            EXPECT_FLOAT_EQ(chain.position(chain.find({i, 0, 0}))[0], expected[i]) << i;
            EXPECT_FLOAT_EQ(chain.position(chain.find({i, 0, 0}))[1], 0.0f);
        }
        EXPECT_EQ(stats.moves[0], 3u);  // #2, #3, #4 move; #5 stays
        EXPECT_EQ(stats.totalMoves(), 3u);

        chain.resetPositions();
        const Sponsor far{static_cast<uint32_t>(first), {-3.0f, 0.0f, 0.0f}};
        solve(chain, std::span(&far, 1), {.order = order});
        const float dragged[5] = {-3.0f, -1.5f, 0.0f, 1.5f, 3.0f};
        for (int i = 0; i < 5; ++i) {
            EXPECT_FLOAT_EQ(chain.position(chain.find({i, 0, 0}))[0], dragged[i]) << i;
        }
    }
}

// elementsTouched against its meaning: the elements, sponsors aside, whose position changed
// (a move always changes it: by more than the tolerance). Along one axis (counted from the
// moves) and along three (counted from the move counts), each order, one and two threads.
TEST(ChainMail, ElementsTouchedCountsTheElementsThatMoved) {
    const MaterialTable table = test::softAndStiff();
    auto inclusion = [](int i, int j, int k) {
        const int di = i - 8, dj = j - 6, dk = k - 5;
        return uint16_t(di * di + dj * dj + dk * dk <= 9 ? 1 : 0);
    };
    for (const Order order : {Order::Enhanced, Order::EnhancedHeap, Order::Classic}) {
        for (const bool parallel : {false, true}) {
            for (const Vec3f by : {Vec3f{6.5f, 0, 0}, Vec3f{5.5f, -3.0f, 2.5f}}) {
                Lattice l = makeLattice(18, 13, 11, table, inclusion);
                std::vector<Sponsor> face;
                for (int j = 0; j < 13; ++j) {
                    for (int k = 0; k < 11; ++k) {
                        const auto e = static_cast<uint32_t>(l.find({0, j, k}));
                        face.push_back({e, {by[0], j + by[1], k + by[2]}});
                    }
                }
                const std::vector<float> before = snapshot(l);
                ChainMailSolver solver({.order = order, .parallelAxes = parallel});
                const SolveStats s = solver.solve(l, face);
                const std::vector<float> after = snapshot(l);
                uint64_t changed = 0;
                for (size_t e = 0; e < l.size(); ++e) {
                    if (l.restCoord(e)[0] == 0) continue;  // the sponsors
                    bool moved = false;
                    for (int c = 0; c < 3; ++c) {
                        moved |= before[c * l.size() + e] != after[c * l.size() + e];
                    }
                    changed += moved;
                }
                EXPECT_GT(changed, 500u);
                EXPECT_EQ(s.elementsTouched, changed)
                    << int(order) << " parallel " << parallel << " by " << by[1];
            }
        }
    }
}

TEST(ChainMail, HomogeneousEnhancedEqualsClassic) {
    const MaterialTable table = single(Material::isotropic(0.7f, 1.3f, 0.25f));
    auto zero = [](int, int, int) { return uint16_t{0}; };
    Lattice a = makeLattice(12, 11, 10, table, zero);
    Lattice b = makeLattice(12, 11, 10, table, zero);
    const uint32_t e = static_cast<uint32_t>(a.find({5, 6, 4}));
    const Sponsor grab{e, {5.0f + 3.7f, 6.0f - 2.2f, 4.0f + 1.9f}};
    const SolveStats sa = solve(a, std::span(&grab, 1), {.order = Order::Enhanced});
    const SolveStats sb = solve(b, std::span(&grab, 1), {.order = Order::Classic});
    EXPECT_LT(maxDifference(snapshot(a), snapshot(b)), 1e-5f);
    EXPECT_EQ(sa.moves, sb.moves);
    EXPECT_GT(sa.elementsTouched, 100u);
    EXPECT_EQ(checkLinks(a).violated, 0u);
    EXPECT_EQ(checkLinks(b).violated, 0u);

    // A grabbed face, moved obliquely.
    a.resetPositions();
    b.resetPositions();
    std::vector<Sponsor> face;
    for (int j = 0; j < 11; ++j) {
        for (int k = 0; k < 10; ++k) {
            face.push_back({static_cast<uint32_t>(a.find({0, j, k})), {-4.0f, j + 2.5f, k - 1.0f}});
        }
    }
    solve(a, face, {.order = Order::Enhanced});
    solve(b, face, {.order = Order::Classic});
    EXPECT_LT(maxDifference(snapshot(a), snapshot(b)), 1e-5f);
    EXPECT_EQ(checkLinks(a).violated, 0u);
}

/// Soft gel with stiff spherical inclusions.
Lattice inclusions(const MaterialTable& table) {
    return makeLattice(24, 24, 24, table, [](int i, int j, int k) {
        auto in = [&](float cx, float cy, float cz, float r) {
            return (i - cx) * (i - cx) + (j - cy) * (j - cy) + (k - cz) * (k - cz) <= r * r;
        };
        return uint16_t{in(8, 8, 12, 4.5f) || in(16, 15, 9, 4.0f) || in(12, 18, 17, 3.5f)};
    });
}

TEST(ChainMail, InhomogeneousEnhancedExactClassicTears) {
    const MaterialTable table = test::softAndStiff();
    Lattice enhanced = inclusions(table);
    Lattice classic = inclusions(table);
    const uint32_t e = static_cast<uint32_t>(enhanced.find({3, 12, 12}));
    const Sponsor grab{e, {3.0f - 9.0f, 12.0f + 7.0f, 12.0f - 5.0f}};
    const SolveStats se = solve(enhanced, std::span(&grab, 1), {.order = Order::Enhanced});
    const SolveStats sc = solve(classic, std::span(&grab, 1), {.order = Order::Classic});
    const LinkCheck ce = checkLinks(enhanced);
    const LinkCheck cc = checkLinks(classic);
    RecordProperty("enhanced_violated", std::to_string(ce.violated));
    RecordProperty("classic_violated", std::to_string(cc.violated));
    std::printf("violated links: enhanced %llu, classic %llu (max excess %.3f voxel) of %llu\n",
                static_cast<unsigned long long>(ce.violated),
                static_cast<unsigned long long>(cc.violated), cc.maxExcess,
                static_cast<unsigned long long>(cc.links));
    EXPECT_EQ(ce.violated, 0u);
    EXPECT_LE(ce.maxExcess, 1e-4f);
    EXPECT_GT(cc.violated, 0u);
    EXPECT_GT(se.elementsTouched, 1000u);
    EXPECT_GT(sc.elementsTouched, 1000u);
    // Each element moves at most once per axis (Dijkstra order).
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(se.maxMovesPerElement[c], 1u) << c;
        EXPECT_EQ(se.conflicts[c], 0u);
    }
}

TEST(ChainMail, RadixQueueAndBinaryHeapAgree) {
    const MaterialTable table = test::softAndStiff();
    Lattice radix = inclusions(table);
    Lattice heap = inclusions(table);
    std::vector<Sponsor> push;
    for (int j = 10; j < 14; ++j) {
        for (int k = 10; k < 14; ++k) {
            push.push_back({static_cast<uint32_t>(radix.find({23, j, k})),
                            {23.0f - 8.0f, j + 3.0f, k + 0.5f}});
        }
    }
    const SolveStats sr = solve(radix, push, {.order = Order::Enhanced});
    const SolveStats sh = solve(heap, push, {.order = Order::EnhancedHeap});
    EXPECT_LT(maxDifference(snapshot(radix), snapshot(heap)), 1e-5f);
    EXPECT_EQ(sr.moves, sh.moves);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(sh.maxMovesPerElement[c], 1u);
    EXPECT_EQ(checkLinks(heap).violated, 0u);
}

/// Grab `step` (0 to 5) of a sequence in changing directions on the inclusions block: one of
/// three elements moved from where it is now.
Sponsor deformingGrab(const Lattice& l, int step) {
    static const int grabbed[3][3] = {{3, 12, 12}, {20, 5, 18}, {12, 21, 4}};
    static const float moves[6][3] = {{-6, 4, 2},   {5, -3, 6}, {2, 7, -5},
                                      {-4, -6, -3}, {7, 2, 1},  {-3, 5, -7}};
    const int* g = grabbed[step % 3];
    const auto e = static_cast<uint32_t>(l.find({g[0], g[1], g[2]}));
    const Vec3f at = l.position(e);
    return {e, {at[0] + moves[step][0], at[1] + moves[step][1], at[2] + moves[step][2]}};
}

// The vitrectomy loop solves again and again from the state the last solve left, where many
// links sit at their limits (zero slack). Grabs in changing directions from such states must
// stay exact, and both queues must agree to the bit: on the solve's grid (see solveGrid) float
// rounding cannot reorder the pops, so each element moves once whichever queue orders ties.
TEST(ChainMail, RepeatedGrabsFromDeformedStatesStayExact) {
    const MaterialTable table = test::softAndStiff();
    Lattice radix = inclusions(table);
    Lattice heap = inclusions(table);
    uint64_t total = 0;
    for (int step = 0; step < 6; ++step) {
        const Sponsor grab = deformingGrab(radix, step);
        const SolveStats sr = solve(radix, std::span(&grab, 1), {.order = Order::Enhanced});
        const SolveStats sh = solve(heap, std::span(&grab, 1), {.order = Order::EnhancedHeap});
        total += sr.totalMoves();
        EXPECT_EQ(checkLinks(radix).violated, 0u) << step;
        EXPECT_EQ(checkLinks(heap).violated, 0u) << step;
        EXPECT_EQ(maxDifference(snapshot(radix), snapshot(heap)), 0.0f) << step;
        EXPECT_EQ(sr.moves, sh.moves) << step;
        for (int c = 0; c < 3; ++c) EXPECT_LE(sr.maxMovesPerElement[c], 1u) << step;
        for (int c = 0; c < 3; ++c) EXPECT_LE(sh.maxMovesPerElement[c], 1u) << step;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(sr.conflicts[c], 0u) << step;
    }
    EXPECT_GT(total, 20000u);
}

TEST(ChainMail, RigidInclusionMovesAsABlock) {
    MaterialTable table;
    table.add(Material::isotropic(0.7f, 1.4f, 0.3f));
    table.add(Material::rigid());
    auto inBlock = [](int i, int j, int k) {
        return i >= 6 && i < 11 && j >= 5 && j < 9 && k >= 7 && k < 12;
    };
    Lattice l = makeLattice(18, 16, 18, table,
                            [&](int i, int j, int k) { return uint16_t{inBlock(i, j, k)}; });
    const Vec3f d{4.25f, -2.5f, 3.75f};
    const Sponsor grab{static_cast<uint32_t>(l.find({8, 7, 9})), {8 + d[0], 7 + d[1], 9 + d[2]}};
    solve(l, std::span(&grab, 1));
    int count = 0;
    for (size_t e = 0; e < l.size(); ++e) {
        const Coord3& r = l.restCoord(e);
        if (!inBlock(r[0], r[1], r[2])) continue;
        ++count;
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(l.displacement(e)[c], d[c], 1e-5f) << e;
    }
    EXPECT_EQ(count, 5 * 4 * 5);
    EXPECT_EQ(checkLinks(l).violated, 0u);
}

TEST(ChainMail, DeterministicBitForBitAcrossThreadCounts) {
    const MaterialTable table = test::softAndStiff();
    std::vector<std::vector<float>> results;
    for (int run = 0; run < 4; ++run) {
        const int threads = run % 2 ? 1 : 2;
        tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        Lattice l = inclusions(table);
        std::vector<Sponsor> sponsors;
        for (int j = 0; j < 24; j += 3) {
            sponsors.push_back({static_cast<uint32_t>(l.find({0, j, 5})), {-6.0f, j + 4.0f, 2.0f}});
        }
        solve(l, sponsors, {.order = Order::Enhanced, .parallelAxes = run < 2});
        results.push_back(snapshot(l));
    }
    for (size_t r = 1; r < results.size(); ++r) {
        ASSERT_EQ(results[r].size(), results[0].size());
        EXPECT_EQ(
            std::memcmp(results[r].data(), results[0].data(), results[0].size() * sizeof(float)), 0)
            << "run " << r;
    }
}

// A solve from a state where every link holds on the solve's grid (Lattice::exactGrid) skips
// the neighbours that already moved the same way (AxisProblem::exactStart). The same grabs on
// a twin lattice whose flag is cleared before each solve, so that its solves examine every
// neighbour, must give the same bytes and the same counts, with both queues.
TEST(ChainMail, ExactStartSkipsMovedNeighboursWithTheSameResult) {
    const MaterialTable table = test::softAndStiff();
    for (Order order : {Order::Enhanced, Order::EnhancedHeap}) {
        Lattice exact = inclusions(table);
        Lattice full = inclusions(table);
        int exactAxes = 0;
        for (int step = 0; step < 6; ++step) {
            const Sponsor grab = deformingGrab(exact, step);
            for (int c = 0; c < 3; ++c) full.setExactGrid(c, 0.0f);
            const SolveOptions options{.order = order, .parallelAxes = false};
            const SolveStats se = solve(exact, std::span(&grab, 1), options);
            const SolveStats sf = solve(full, std::span(&grab, 1), options);
            const std::vector<float> a = snapshot(exact), b = snapshot(full);
            EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << step;
            EXPECT_EQ(se.moves, sf.moves) << step;
            EXPECT_EQ(se.pushes, sf.pushes) << step;
            EXPECT_EQ(se.conflicts, sf.conflicts) << step;
            EXPECT_EQ(se.maxMovesPerElement, sf.maxMovesPerElement) << step;
            for (int c = 0; c < 3; ++c) {
                exactAxes += se.exactStart[c];
                EXPECT_FALSE(sf.exactStart[c]);
            }
        }
        // One grabbed element leaves every link inside its limits: each solve starts exact.
        EXPECT_EQ(exactAxes, 18) << int(order);
        EXPECT_EQ(checkLinks(exact).violated, 0u);
    }
}

// exactGrid is kept only while every link holds exactly: a solve that leaves one outside its
// limits (a pinned element that cannot follow, two sponsors pulled apart, a conflict) forgets
// it for that axis, and so do Classic ChainMail, relaxation and any write access.
TEST(ChainMail, ExactGridIsKeptOnlyWhileEveryLinkHolds) {
    const MaterialTable table = single(Material::isotropic(0.8f, 1.2f, 0.2f));
    auto strip = [&] {
        return makeLattice(10, 3, 1, table, [](int, int, int) { return uint16_t{0}; });
    };
    auto at = [](const Lattice& l, int i, int j) {
        return static_cast<uint32_t>(l.find({i, j, 0}));
    };
    {
        Lattice l = strip();
        for (int c = 0; c < 3; ++c) EXPECT_EQ(l.exactGrid(c), 0.5f);
        const Sponsor grab{at(l, 9, 1), {13.0f, 1.5f, 0.0f}};
        const SolveStats s = solve(l, std::span(&grab, 1));
        const float step = solveGrid(l, std::span(&grab, 1));
        for (int c = 0; c < 3; ++c) {
            EXPECT_TRUE(s.exactStart[c]);
            EXPECT_EQ(l.exactGrid(c), step);
        }
        EXPECT_EQ(checkLinks(l).violated, 0u);
        l.setPosition(0, l.position(0));
        for (int c = 0; c < 3; ++c) EXPECT_EQ(l.exactGrid(c), 0.0f);
        const SolveStats after = solve(l, std::span(&grab, 1));
        for (int c = 0; c < 3; ++c) EXPECT_FALSE(after.exactStart[c]);
        l.resetPositions();
        (void)l.positions(1);  // write access
        EXPECT_EQ(l.exactGrid(0), 0.5f);
        EXPECT_EQ(l.exactGrid(1), 0.0f);
        EXPECT_EQ(l.exactGrid(2), 0.5f);
    }
    {
        Lattice l = strip();
        l.setPinned(at(l, 6, 1), true);
        const Sponsor grab{at(l, 9, 1), {13.0f, 1.0f, 0.0f}};
        solve(l, std::span(&grab, 1));
        EXPECT_EQ(l.exactGrid(0), 0.0f);  // the 6-7 link stays overstretched
        EXPECT_GT(l.exactGrid(1), 0.0f);
        EXPECT_GT(checkLinks(l).violated, 0u);
    }
    {
        Lattice l = strip();
        const Sponsor apart[2] = {{at(l, 4, 1), {3.0f, 1.0f, 0.0f}},
                                  {at(l, 5, 1), {7.0f, 1.0f, 0.0f}}};
        solve(l, apart);
        EXPECT_EQ(l.exactGrid(0), 0.0f);
        EXPECT_GT(checkLinks(l).violated, 0u);
    }
    {
        Lattice l = strip();
        // Element (5, 1) is pushed up by one sponsor and down by the other.
        const Sponsor squeeze[2] = {{at(l, 4, 1), {7.0f, 1.0f, 0.0f}},
                                    {at(l, 6, 1), {3.0f, 1.0f, 0.0f}}};
        const SolveStats s = solve(l, squeeze);
        EXPECT_GT(s.conflicts[0], 0u);
        EXPECT_EQ(l.exactGrid(0), 0.0f);
    }
    {
        Lattice l = strip();
        const Sponsor grab{at(l, 9, 1), {13.0f, 1.0f, 0.0f}};
        const SolveStats s = solve(l, std::span(&grab, 1), {.order = Order::Classic});
        for (int c = 0; c < 3; ++c) {
            EXPECT_FALSE(s.exactStart[c]);
            EXPECT_EQ(l.exactGrid(c), 0.0f);
        }
        l.resetPositions();
        solve(l, std::span(&grab, 1));
        relax(l);
        for (int c = 0; c < 3; ++c) EXPECT_EQ(l.exactGrid(c), 0.0f);
    }
}

// From a start with a link already outside its limits, Dijkstra's order can bring an element
// a larger offer after it moved: here (3, 1) moves for its shear link to (3, 0) before (2, 1),
// which starts half a voxel ahead (its link to (3, 1) compressed), comes out and pushes it
// further. The solver takes that offer (a second move) and ends with every link inside its
// limits; skipping moved neighbours, as from an exact start, would leave the link compressed.
TEST(ChainMail, InvalidStartTakesLaterOffers) {
    for (Order order : {Order::Enhanced, Order::EnhancedHeap}) {
        const MaterialTable table = single(Material::isotropic(0.8f, 1.2f, 0.2f));
        Lattice l = makeLattice(20, 2, 1, table, [](int, int, int) { return uint16_t{0}; });
        const auto ahead = static_cast<uint32_t>(l.find({2, 1, 0}));
        l.setPosition(ahead, {2.5f, 1.0f, 0.0f});
        EXPECT_EQ(l.exactGrid(0), 0.0f);
        std::vector<Sponsor> push;
        for (int j = 0; j < 2; ++j) {
            push.push_back({static_cast<uint32_t>(l.find({0, j, 0})), {3.0f, float(j), 0.0f}});
        }
        const SolveStats s = solve(l, push, {.order = order, .parallelAxes = false});
        EXPECT_FALSE(s.exactStart[0]);
        EXPECT_EQ(s.maxMovesPerElement[0], 2u) << int(order);
        EXPECT_EQ(checkLinks(l).violated, 0u) << int(order);
        EXPECT_NEAR(l.position(l.find({3, 1, 0}))[0], 4.6f + 0.8f, 1e-3f);
    }
}

// The face x = 0 of the inclusions block, each element moved by `by`.
std::vector<Sponsor> movedFace(const Lattice& l, const Vec3f& by) {
    std::vector<Sponsor> face;
    for (int j = 0; j < 24; ++j) {
        for (int k = 0; k < 24; ++k) {
            const auto e = static_cast<uint32_t>(l.find({0, j, k}));
            const Vec3f p = l.position(e);
            face.push_back({e, {p[0] + by[0], p[1] + by[1], p[2] + by[2]}});
        }
    }
    return face;
}

// With two threads the solver splits the axis with the most to do between them (the halves
// run in any interleaving and exchange offers as messages). Its result must be the one thread's
// to the bit, from fresh and from deformed states, while each half's wave crosses stiff
// inclusions and the cut.
TEST(ChainMail, SplitSolveMatchesOneThreadBitForBit) {
    const MaterialTable table = test::softAndStiff();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    Lattice split = inclusions(table);
    Lattice single = inclusions(table);
    ChainMailSolver splitSolver({.order = Order::Enhanced, .splitMinElements = 0});
    ChainMailSolver singleSolver({.order = Order::Enhanced, .parallelAxes = false});
    // Each grab moves every sponsor the same way on each axis, the heaviest first along x.
    // Ten solves: the halves' timings may move the cut between them (the result must not
    // depend on where it is). The threads first solve the other two axes, and the first done
    // starts the split alone: in {9, 0, 8} this thread's axis (y) has nothing to do, so it
    // steps both halves for most of the split, or all of it, before the other takes one.
    const Vec3f grabs[5] = {{9, 2, -1}, {-3, 7, 1}, {2, -1, -8}, {6, 3, 2}, {9, 0, 8}};
    for (int step = 0; step < 10; ++step) {
        const SolveStats ss = splitSolver.solve(split, movedFace(split, grabs[step % 5]));
        const SolveStats s1 = singleSolver.solve(single, movedFace(single, grabs[step % 5]));
        const std::vector<float> a = snapshot(split), b = snapshot(single);
        ASSERT_EQ(a.size(), b.size());
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << step;
        EXPECT_EQ(checkLinks(split).violated, 0u) << step;
        EXPECT_GT(ss.totalMoves(), 10000u) << step;
        EXPECT_GE(ss.totalMoves(), s1.totalMoves()) << step;  // moves twice, never fewer
    }
    // The split ran (where two threads exist), on every solve.
    if (tbb::this_task_arena::max_concurrency() >= 2) {
        EXPECT_EQ(splitSolver.splitSolves(), 10u);
        EXPECT_EQ(splitSolver.splitRetries(), 0u);
    }
}

// The cut between the halves follows their timings: a layer moves when the gap between the
// halves' busy seconds exceeds what one layer of the busier half costs, never below one layer.
TEST(ChainMail, SplitCutMovesTowardTheBusierHalfWhenTheGapExceedsALayer) {
    using impl::cutShiftWanted;
    EXPECT_EQ(cutShiftWanted({0.040, 0.030}, {8, 8}), -1);  // gap 10 ms > a lower layer, 5 ms
    EXPECT_EQ(cutShiftWanted({0.030, 0.040}, {8, 8}), 1);
    EXPECT_EQ(cutShiftWanted({0.033, 0.030}, {8, 8}), 0);  // 3 ms < 4.1 ms: a move would overshoot
    EXPECT_EQ(cutShiftWanted({0.030, 0.033}, {8, 8}), 0);
    EXPECT_EQ(cutShiftWanted({0.040, 0.010}, {1, 15}), 0);  // a half keeps its last layer
    EXPECT_EQ(cutShiftWanted({0.010, 0.040}, {15, 1}), 0);
    EXPECT_EQ(cutShiftWanted({0.040, 0.010}, {2, 14}), -1);
}

// One solver, two lattices of the same size whose last blocks lie on either side of the cut:
// the halves (and the edge elements, the only ones that route offers) are those of the lattice
// solved, not the last one's.
TEST(ChainMail, SplitSolverReusedOnAnotherLatticeOfTheSameSize) {
    const MaterialTable table = test::softAndStiff();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    auto withBlock = [&](int j0) {
        return makeLattice(
            32, 24, 24, table, [](int, int, int) { return uint16_t{0}; },
            [j0](int i, int j, int k) { return i < 24 || (j >= j0 && j < j0 + 8 && k >= 16); });
    };
    ChainMailSolver splitSolver({.order = Order::Enhanced, .splitMinElements = 0});
    for (const int j0 : {0, 16, 0}) {
        Lattice split = withBlock(j0);
        Lattice single = withBlock(j0);
        ASSERT_EQ(split.size(), 28u * 512u);
        splitSolver.solve(split, movedFace(split, {9, 2, -1}));
        solve(single, movedFace(single, {9, 2, -1}),
              {.order = Order::Enhanced, .parallelAxes = false});
        const std::vector<float> a = snapshot(split), b = snapshot(single);
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << j0;
        EXPECT_EQ(checkLinks(split).violated, 0u) << j0;
        // The far block moved: the wave crossed into it.
        const auto far = static_cast<uint32_t>(split.find({31, j0 + 4, 20}));
        EXPECT_GT(split.position(far)[0], 31.5f) << j0;
    }
    if (tbb::this_task_arena::max_concurrency() >= 2) {
        EXPECT_EQ(splitSolver.splitSolves(), 3u);
        EXPECT_EQ(splitSolver.splitRetries(), 0u);
    }
}

// Sponsors pulling one axis both ways are not monotone: one thread solves that axis. A start
// state with a link already overstretched next to a sponsor is found by the sponsors' visit
// and also left to one thread. Both match the single-threaded solve.
TEST(ChainMail, SplitSolveLeavesNonMonotoneAxesToOneThread) {
    const MaterialTable table = test::softAndStiff();
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    for (int variant = 0; variant < 2; ++variant) {
        Lattice split = inclusions(table);
        std::vector<Sponsor> face = movedFace(split, {5, 0, 0});
        if (variant == 0) {
            for (size_t i = 0; i < face.size(); i += 2) face[i].target[0] -= 7;  // half pull back
        } else {
            // The +x neighbour of a sponsor sits 7 voxels out: even after the sponsor moved up,
            // its link is overstretched, and the sponsor's visit pulls
            // it back down while every sponsor moves up.
            const auto n = static_cast<uint32_t>(split.find({1, 12, 12}));
            const Vec3f p = split.position(n);
            split.setPosition(n, {p[0] + 7, p[1], p[2]});
        }
        Lattice single = split;
        ChainMailSolver splitSolver({.order = Order::Enhanced, .splitMinElements = 0});
        splitSolver.solve(split, face);
        solve(single, face, {.order = Order::Enhanced, .parallelAxes = false});
        const std::vector<float> a = snapshot(split), b = snapshot(single);
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << variant;
        if (tbb::this_task_arena::max_concurrency() >= 2) {
            EXPECT_EQ(splitSolver.splitSolves(), variant == 0 ? 0u : 1u) << variant;
            EXPECT_EQ(splitSolver.splitRetries(), variant == 0 ? 0u : 1u) << variant;
        }
    }
}

TEST(ChainMail, PinnedElementsHoldAndBlockTheWave) {
    for (Order order : {Order::Enhanced, Order::EnhancedHeap, Order::Classic}) {
        const MaterialTable table = single(Material::isotropic(0.8f, 1.2f, 0.2f));
        Lattice l = makeLattice(10, 1, 1, table, [](int, int, int) { return uint16_t{0}; });
        const uint32_t pin = static_cast<uint32_t>(l.find({6, 0, 0}));
        l.setPinned(pin, true);
        const Sponsor grab{static_cast<uint32_t>(l.find({9, 0, 0})), {13.0f, 0.0f, 0.0f}};
        solve(l, std::span(&grab, 1), {.order = order});
        EXPECT_FLOAT_EQ(l.position(pin)[0], 6.0f);
        for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(l.position(l.find({i, 0, 0}))[0], float(i));
        // Each link's limits lie on the solve's grid, at most one step (per half) inside.
        const float step = solveGrid(l, std::span(&grab, 1));
        EXPECT_NEAR(l.position(l.find({8, 0, 0}))[0], 13.0f - 1.2f, 2 * step);
        EXPECT_NEAR(l.position(l.find({7, 0, 0}))[0], 13.0f - 2.4f, 4 * step);
        // The pin cannot follow: the 6-7 link stays overstretched, and is reported.
        EXPECT_EQ(checkLinks(l).violated, 1u);
    }
}

TEST(ChainMail, TwoDimensionalLatticeStaysInItsPlane) {
    std::vector<float> gray(20 * 12, 1.0f);
    for (int y = 3; y < 9; ++y) gray[y * 20 + 6] = 0.0f;  // a rigid hair
    Lattice l = Lattice::fromImage(
        gray, 20, 12,
        MaterialTable::linearRamp(Material::rigid(), Material::isotropic(0.6f, 1.6f, 0.5f)));
    EXPECT_EQ(l.size(), 240u);
    const Sponsor grab{static_cast<uint32_t>(l.find({19, 6, 0})), {26.0f, 8.0f, 0.0f}};
    const SolveStats s = solve(l, std::span(&grab, 1));
    EXPECT_EQ(s.moves[2], 0u);
    EXPECT_EQ(checkLinks(l).violated, 0u);
    for (size_t e = 0; e < l.size(); ++e) EXPECT_EQ(l.position(e)[2], 0.0f);
    // The rigid hair moved as one piece in x.
    const float hx = l.displacement(l.find({6, 3, 0}))[0];
    for (int y = 3; y < 9; ++y) EXPECT_NEAR(l.displacement(l.find({6, y, 0}))[0], hx, 1e-5f);
}

TEST(ChainMail, BadInputThrowsAndLeavesTheLatticeAlone) {
    const MaterialTable table = test::softAndStiff();
    Lattice l = inclusions(table);
    const std::vector<float> before = snapshot(l);
    auto expectRejected = [&](std::vector<Sponsor> sponsors, const char* needle) {
        try {
            solve(l, sponsors);
            ADD_FAILURE() << "no exception for " << needle;
        } catch (const ValueError& e) {
            EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
        }
        EXPECT_EQ(snapshot(l), before);
    };
    expectRejected({{0, {1, 2, 3}}, {5, {NAN, 0, 0}}}, "non-finite");
    expectRejected({{0, {INFINITY, 0, 0}}}, "non-finite");
    expectRejected({{static_cast<uint32_t>(l.size()), {0, 0, 0}}}, "names element");
    expectRejected({{3, {1, 1, 1}}, {3, {2, 2, 2}}}, "sponsor");
    const uint32_t gone = 7;
    l.remove(std::span(&gone, 1));
    const std::vector<float> afterCut = snapshot(l);
    EXPECT_EQ(afterCut, before);
    expectRejected({{gone, {0, 0, 0}}}, "removed");
    Lattice empty;
    const Sponsor s{0, {0, 0, 0}};
    EXPECT_THROW(solve(empty, std::span(&s, 1)), ValueError);

    // One solver, reused: a rejected list leaves no mark behind (the duplicate check keeps one
    // bit per element between solves), so the same elements are accepted next time.
    ChainMailSolver solver;
    Lattice again = inclusions(table);
    try {
        solver.solve(again, std::vector<Sponsor>{{3, {1, 1, 1}}, {4, {1, 1, 1}}, {3, {2, 2, 2}}});
        ADD_FAILURE() << "no exception for a duplicate sponsor";
    } catch (const ValueError& e) {
        EXPECT_STREQ(e.what(), "solve: element 3 is sponsor 0 and 2");
    }
    EXPECT_THROW(solver.solve(again, std::vector<Sponsor>{{3, {1, 1, 1}}, {4, {NAN, 0, 0}}}),
                 ValueError);
    EXPECT_EQ(snapshot(again), before);
    const std::vector<Sponsor> fine{{3, again.position(3)}, {4, again.position(4)}};
    EXPECT_NO_THROW(solver.solve(again, fine));
}

// The solver's kernels run as an x86-64-v3 clone or a baseline one, whichever the processor
// takes (core/KernelTarget.h), and the sanitizer build has no clones at all. Every one must
// give the same bytes: these digests (FNV-1a of the positions) are the baseline clone's, so a
// clone, a compiler or a flag (a fused multiply-add, -ffast-math) that changes a single bit of
// a solve fails here on whatever processor runs the suite.
uint64_t digest(const Lattice& l) {
    const std::vector<float> v = snapshot(l);
    return fnv1a(v.data(), v.size() * sizeof(float));
}

TEST(ChainMail, SameBytesFromEveryKernelBuild) {
    const MaterialTable table = test::softAndStiff();
    const struct {
        Order order;
        bool parallel;
        uint64_t expected;
    } cases[] = {{Order::Enhanced, false, 12067859149088523412u},
                 {Order::Enhanced, true, 12067859149088523412u},
                 {Order::EnhancedHeap, false, 12067859149088523412u},
                 {Order::Classic, false, 10005952315562954464u}};
    for (const auto& c : cases) {
        Lattice l = inclusions(table);
        ChainMailSolver solver(
            {.order = c.order, .parallelAxes = c.parallel, .splitMinElements = 0});
        solver.solve(l, movedFace(l, {5.5f, -3.25f, 2.75f}));
        solver.solve(l, movedFace(l, {-2.0f, 1.5f, -4.25f}));
        EXPECT_EQ(digest(l), c.expected) << "order " << int(c.order) << " parallel " << c.parallel;
    }
}

}  // namespace
}  // namespace vitreo::core
