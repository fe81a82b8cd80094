// The procedural fundus against the published anatomy it cites (scenes/README.md), measured
// from its vessels and from the pixels it paints: the disc's place and size, the calibres of
// arteries and veins at the disc, Murray's law at every branching, the avascular fovea, the
// darker macula; seeded, so that the same seed paints the same bytes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tools/scene/Fundus.h"

using namespace vitreo;

namespace {

constexpr double kRetinaMm = 11.2, kMaxAngle = 2.5;
constexpr int kSize = 1024;

double mmPerPx() {
    return kRetinaMm * kMaxAngle / (0.5 * kSize);
}

// Linear luminance of the painted texel at `mm` (X nasal, Y superior), decoded here.
double luminanceAt(const render::TextureImage& img, const Eigen::Vector2d& mm) {
    const int i = int(mm.x() / mmPerPx() + 0.5 * kSize), j = int(0.5 * kSize - mm.y() / mmPerPx());
    const std::uint8_t* p = &img.rgba[(std::size_t(j) * kSize + std::size_t(i)) * 4];
    auto lin = [](std::uint8_t v) {
        const double c = v / 255.0;
        return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    };
    return 0.2126 * lin(p[0]) + 0.7152 * lin(p[1]) + 0.0722 * lin(p[2]);
}

}  // namespace

TEST(Fundus, AnatomyWithinPublishedRanges) {
    const FundusAnatomy a = makeFundusAnatomy({});
    // Fovea 4-4.5 mm temporal to the disc centre and 0.5-0.8 mm below it; disc 1.7 x 1.9 mm.
    EXPECT_GE(a.discMm.x(), 4.0);
    EXPECT_LE(a.discMm.x(), 4.5);
    EXPECT_GE(a.discMm.y(), 0.5);
    EXPECT_LE(a.discMm.y(), 0.8);
    EXPECT_NEAR(2 * a.discRadiiMm.x(), 1.7, 0.1);
    EXPECT_NEAR(2 * a.discRadiiMm.y(), 1.9, 0.1);
    int mainArteries = 0, mainVeins = 0;
    for (const FundusVessel& v : a.vessels) {
        ASSERT_GE(v.pointsMm.size(), 2u);
        if (v.depth != 0) continue;
        // Near the disc: arteries 100-120 um, veins 130-150 um.
        const double d = v.diametersMm.front();
        if (v.artery) {
            ++mainArteries;
            EXPECT_GE(d, 0.100);
            EXPECT_LE(d, 0.120);
        } else {
            ++mainVeins;
            EXPECT_GE(d, 0.130);
            EXPECT_LE(d, 0.150);
        }
        EXPECT_LT((v.pointsMm.front() - a.discMm).norm(), 0.2) << "a main vessel leaves the disc";
    }
    EXPECT_EQ(mainArteries, 4);
    EXPECT_EQ(mainVeins, 4);
    // No vessel inside the avascular zone; the temporal arcades pass above and below the
    // fovea (some point of a main vessel lies temporal of it, X < 0, above and below).
    bool above = false, below = false;
    for (const FundusVessel& v : a.vessels) {
        for (std::size_t k = 0; k < v.pointsMm.size(); ++k)
            EXPECT_GE(v.pointsMm[k].norm(), a.avascularRadiusMm);
        if (v.depth == 0)
            for (const Eigen::Vector2d& p : v.pointsMm) {
                above |= p.x() < 0 && p.y() > 1.5;
                below |= p.x() < 0 && p.y() < -1.5;
            }
    }
    EXPECT_TRUE(above && below);
}

TEST(Fundus, BranchesFollowMurraysLaw) {
    // A child branch starts where its parent continues: at that point the parent's diameter
    // before the split cubed equals the parent's after plus the child's, cubed.
    const FundusAnatomy a = makeFundusAnatomy({7, 0.5, 0.5});
    int checked = 0;
    for (const FundusVessel& child : a.vessels) {
        if (child.depth == 0) continue;
        for (const FundusVessel& parent : a.vessels) {
            if (parent.depth != child.depth - 1 || parent.artery != child.artery) continue;
            for (std::size_t k = 1; k < parent.pointsMm.size(); ++k) {
                if ((parent.pointsMm[k] - child.pointsMm.front()).norm() > 1e-12) continue;
                const double before = parent.diametersMm[k - 1] * std::exp(-0.04 / 25.0);
                const double after = parent.diametersMm[k], c = child.diametersMm.front();
                EXPECT_NEAR(std::pow(before, 3), std::pow(after, 3) + std::pow(c, 3),
                            1e-9 * std::pow(before, 3) + 1e-15);
                EXPECT_LT(c, before);
                ++checked;
            }
        }
    }
    EXPECT_GT(checked, 10);
}

TEST(Fundus, PaintedDiscMaculaAndVessels) {
    const FundusSpec spec;
    const FundusAnatomy a = makeFundusAnatomy(spec);
    const render::TextureImage img = paintFundus(a, spec, kRetinaMm, kMaxAngle, kSize);
    ASSERT_EQ(img.rgba.size(), std::size_t(kSize) * kSize * 4);
    // The disc is the brightest part, its cup brighter still; the macula darker than the fundus
    // 3.5 mm away from the fovea on the temporal side.
    // The cup: its brightest texels (the vessels' trunks cross its centre).
    double cup = 0;
    for (double dx = -0.2; dx <= 0.2; dx += 0.02)
        for (double dy = -0.2; dy <= 0.2; dy += 0.02)
            cup = std::max(cup, luminanceAt(img, a.discMm + Eigen::Vector2d(dx, dy)));
    const double rim = luminanceAt(img, a.discMm + Eigen::Vector2d(0.6, 0));
    const double fovea = luminanceAt(img, {0.1, 0.1});
    const double around = luminanceAt(img, {-3.5, 0.0});
    EXPECT_GT(cup, rim);
    EXPECT_GT(rim, 2 * around);
    EXPECT_LT(fovea, 0.8 * around);
    // Vessels are darker than the fundus beside them: at the middle of every main vein.
    for (const FundusVessel& v : a.vessels) {
        if (v.depth != 0 || v.artery || v.pointsMm.size() < 200) continue;
        const std::size_t k = v.pointsMm.size() / 2;
        const Eigen::Vector2d p = v.pointsMm[k];
        const Eigen::Vector2d t = (v.pointsMm[k + 1] - p).normalized();
        const Eigen::Vector2d side = p + 0.4 * Eigen::Vector2d(-t.y(), t.x());
        EXPECT_LT(luminanceAt(img, p), 0.7 * luminanceAt(img, side));
    }
}

TEST(Fundus, SameSeedSameBytesOtherSeedOtherVessels) {
    const FundusSpec one{3, 0.5, 0.5}, other{4, 0.5, 0.5};
    const auto paint = [](const FundusSpec& s) {
        return paintFundus(makeFundusAnatomy(s), s, kRetinaMm, kMaxAngle, 256).rgba;
    };
    EXPECT_EQ(paint(one), paint(one));
    EXPECT_NE(paint(one), paint(other));
    // More pigment, a darker fundus.
    const FundusSpec dark{3, 1.0, 0.5};
    const auto a = makeFundusAnatomy(one);
    EXPECT_LT(luminanceAt(paintFundus(a, dark, kRetinaMm, kMaxAngle, kSize), {-3.5, 0}),
              luminanceAt(paintFundus(a, one, kRetinaMm, kMaxAngle, kSize), {-3.5, 0}));
}
