#include "tools/scene/Fundus.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tools/imaging/Srgb.h"

namespace vitreo {

namespace {

// Published fundus figures (scenes/README.md: Jonas et al. 1988, Atchison & Smith 2000,
// Hubbard et al. 1999), rounded to the middle of their ranges.
constexpr double kDiscNasalMm = 4.25;  // fovea 4-4.5 mm temporal to the disc centre
constexpr double kDiscAboveMm = 0.65;  // and 0.5-0.8 mm below it
constexpr double kDiscWidthMm = 1.7, kDiscHeightMm = 1.9;
constexpr double kCupToDisc = 0.3;
constexpr double kMaculaMm = 5.5, kFoveaMm = 1.5, kFoveolaMm = 0.35;
constexpr double kAvascularRadiusMm = 0.25;         // the central 0.5 mm has no vessels
constexpr double kArteryMm = 0.11, kVeinMm = 0.14;  // near the disc: 100-120 and 130-150 um

// A small deterministic generator (SplitMix64), so that the anatomy does not depend on a
// standard library's distributions.
class Random {
public:
    explicit Random(std::uint64_t seed) : mState(seed * 0x9E3779B97F4A7C15ull + 1) {}
    double uniform() {  // [0, 1)
        std::uint64_t z = (mState += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return double((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    }
    double uniform(double a, double b) { return a + (b - a) * uniform(); }

private:
    std::uint64_t mState;
};

struct Growth {
    bool artery;
    int depth;
    Eigen::Vector2d start;
    double heading;    // radians, 0 nasal (+X), pi/2 superior
    double curvature;  // radians per mm, decaying along the vessel
    double diameterMm;
    double lengthMm;
    double outerSide;  // +1 / -1: the side away from the macula, where most branches go
};

constexpr double kStepMm = 0.04;
constexpr double kTaperMm = 25.0;         // diameter e-folding length along a vessel
constexpr double kMinDiameterMm = 0.045;  // about two texels of the default texture
constexpr int kMaxDepth = 3;
// Small branches stop short of the fovea: only the arcades' twigs reach into the macula.
constexpr double kTwigMm = 0.05, kTwigStopMm = 1.0;
constexpr double kReachMm = 24.0;  // vessels end this far from the fovea

void grow(const Growth& g, const FundusAnatomy& a, Random& rng, std::vector<FundusVessel>& out) {
    FundusVessel v;
    v.artery = g.artery;
    v.depth = g.depth;
    Eigen::Vector2d p = g.start;
    double heading = g.heading, d = g.diameterMm, walked = 0;
    double nextBranch = rng.uniform(2.0, 4.0);
    std::vector<Growth> children;
    while (walked < g.lengthMm && d >= kMinDiameterMm) {
        v.pointsMm.push_back(p);
        v.diametersMm.push_back(d);
        if (p.norm() < a.avascularRadiusMm + d || p.norm() > kReachMm) break;
        if (d < kTwigMm && p.norm() < kTwigStopMm) break;
        heading += g.curvature * std::exp(-walked / 6.0) * kStepMm + rng.uniform(-0.04, 0.04);
        p += kStepMm * Eigen::Vector2d(std::cos(heading), std::sin(heading));
        walked += kStepMm;
        d *= std::exp(-kStepMm / kTaperMm);
        if (walked >= nextBranch && g.depth < kMaxDepth) {
            // Dichotomous branching with Murray's law: the parent keeps (d^3 - c^3)^(1/3).
            const double share = rng.uniform(0.55, 0.8);
            const double c = d * share;
            d = std::cbrt(std::max(d * d * d - c * c * c, 0.0));
            const double side = rng.uniform() < 0.7 ? g.outerSide : -g.outerSide;
            Growth child{g.artery,
                         g.depth + 1,
                         p,
                         heading + side * rng.uniform(0.6, 1.0),
                         rng.uniform(-0.1, 0.1),
                         c,
                         (g.lengthMm - walked) * rng.uniform(0.3, 0.6) + 1.0,
                         side};
            children.push_back(child);
            nextBranch = walked + rng.uniform(2.0, 4.0) * std::max(d / kArteryMm, 0.5);
        }
    }
    if (v.pointsMm.size() >= 2) out.push_back(std::move(v));
    for (const Growth& c : children) grow(c, a, rng, out);
}

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3 - 2 * t);
}

// Value noise on the integer lattice, hashed from the cell and the seed, smoothly interpolated.
double hashCell(std::int64_t x, std::int64_t y, std::uint32_t seed) {
    std::uint64_t h = std::uint64_t(x) * 0x8DA6B343ull ^ std::uint64_t(y) * 0xD8163841ull ^
                      std::uint64_t(seed) * 0xCB1AB31Full;
    h ^= h >> 33;
    h *= 0xFF51AFD7ED558CCDull;
    h ^= h >> 33;
    return double(h >> 11) * 0x1.0p-53;
}

double valueNoise(double x, double y, std::uint32_t seed) {
    const double fx = std::floor(x), fy = std::floor(y);
    const std::int64_t ix = std::int64_t(fx), iy = std::int64_t(fy);
    const double tx = smoothstep(0, 1, x - fx), ty = smoothstep(0, 1, y - fy);
    const double a = hashCell(ix, iy, seed), b = hashCell(ix + 1, iy, seed);
    const double c = hashCell(ix, iy + 1, seed), e = hashCell(ix + 1, iy + 1, seed);
    return (a + (b - a) * tx) + ((c + (e - c) * tx) - (a + (b - a) * tx)) * ty;
}

// The tigroid pattern: the choroid's vessels showing through thin pigment as a mottle of
// streaks about a millimetre long; fractal noise, stretched along one axis.
double tigroid(const Eigen::Vector2d& p, std::uint32_t seed) {
    double sum = 0, amp = 0.5, freq = 1.0;
    for (int o = 0; o < 3; ++o) {
        sum += amp * valueNoise(p.x() * 1.2 * freq, p.y() * 3.0 * freq, seed + std::uint32_t(o));
        amp *= 0.5;
        freq *= 2.0;
    }
    return sum / 0.875;  // in [0, 1]
}

}  // namespace

FundusAnatomy makeFundusAnatomy(const FundusSpec& spec) {
    FundusAnatomy a;
    a.discMm = {kDiscNasalMm, kDiscAboveMm};
    a.discRadiiMm = {kDiscWidthMm / 2, kDiscHeightMm / 2};
    a.cupToDisc = kCupToDisc;
    a.maculaDiameterMm = kMaculaMm;
    a.foveaDiameterMm = kFoveaMm;
    a.foveolaDiameterMm = kFoveolaMm;
    a.avascularRadiusMm = kAvascularRadiusMm;
    Random rng(spec.seed);
    // The four main branches leave the cup: the temporal ones up and down, then arching
    // temporally (towards -X) around the macula; the nasal ones out towards the nasal periphery.
    // Each is an artery and a vein running side by side.
    struct Main {
        double heading, curvature, length, outer;
    };
    // `outer`: the turn (+1 left, -1 right) away from the macula for the arcades, which curve
    // around it; up and down for the nasal branches.
    const Main mains[] = {{1.75, 0.30, 16, -1},
                          {-1.75, -0.30, 16, 1},  // temporal arcades
                          {1.05, -0.05, 12, 1},
                          {-1.05, 0.05, 12, -1}};  // nasal
    for (const Main& m : mains)
        for (const bool artery : {false, true}) {
            const double offset = artery ? 0.06 : -0.06;
            Growth g{artery,
                     0,
                     a.discMm + offset * Eigen::Vector2d(-std::sin(m.heading), std::cos(m.heading)),
                     m.heading + rng.uniform(-0.08, 0.08),
                     m.curvature * rng.uniform(0.9, 1.1),
                     artery ? kArteryMm : kVeinMm,
                     m.length,
                     m.outer};
            grow(g, a, rng, a.vessels);
        }
    return a;
}

render::TextureImage paintFundus(const FundusAnatomy& a, const FundusSpec& spec,
                                 double retinaRadiusMm, double maxAngleRad, int size) {
    render::TextureImage img;
    img.width = img.height = size;
    img.rgba.assign(std::size_t(size) * std::size_t(size) * 4, 255);
    const double mmPerPx = retinaRadiusMm * maxAngleRad / (0.5 * size);
    auto mmOf = [&](int i, int j) {
        return Eigen::Vector2d((i + 0.5 - 0.5 * size) * mmPerPx, (0.5 * size - j - 0.5) * mmPerPx);
    };
    // Vessel coverage (anti-aliased over one pixel) and the artery's central light reflex.
    const std::size_t n = std::size_t(size) * std::size_t(size);
    std::vector<float> vein(n, 0.0f), artery(n, 0.0f), reflex(n, 0.0f);
    for (const FundusVessel& v : a.vessels) {
        std::vector<float>& cover = v.artery ? artery : vein;
        for (std::size_t k = 0; k + 1 < v.pointsMm.size(); ++k) {
            const Eigen::Vector2d p = v.pointsMm[k], q = v.pointsMm[k + 1];
            const double half = 0.5 * v.diametersMm[k];
            const double pad = half + mmPerPx;
            const int i0 = std::max(0, int((std::min(p.x(), q.x()) - pad) / mmPerPx + 0.5 * size));
            const int i1 =
                std::min(size - 1, int((std::max(p.x(), q.x()) + pad) / mmPerPx + 0.5 * size) + 1);
            const int j0 = std::max(0, int(0.5 * size - (std::max(p.y(), q.y()) + pad) / mmPerPx));
            const int j1 =
                std::min(size - 1, int(0.5 * size - (std::min(p.y(), q.y()) - pad) / mmPerPx) + 1);
            const Eigen::Vector2d pq = q - p;
            for (int j = j0; j <= j1; ++j)
                for (int i = i0; i <= i1; ++i) {
                    const Eigen::Vector2d x = mmOf(i, j);
                    const double t = std::clamp((x - p).dot(pq) / pq.squaredNorm(), 0.0, 1.0);
                    const double dist = (x - (p + t * pq)).norm();
                    const std::size_t at = std::size_t(j) * std::size_t(size) + std::size_t(i);
                    const float c = float(std::clamp(0.5 + (half - dist) / mmPerPx, 0.0, 1.0));
                    cover[at] = std::max(cover[at], c);
                    // The reflex where the artery is wide enough to show one (3 texels).
                    if (v.artery && half > 1.5 * mmPerPx)
                        reflex[at] = std::max(
                            reflex[at], c * float(std::clamp(1.0 - dist / (0.4 * half), 0.0, 1.0)));
                }
        }
    }
    // Linear RGB albedos: the choroid's orange-red, darker and browner with more pigment.
    const Eigen::Vector3d pale(0.70, 0.28, 0.13), dark(0.36, 0.11, 0.05);
    const Eigen::Vector3d choroid = pale + spec.pigmentation * (dark - pale);
    const Eigen::Vector3d veinColour(0.20, 0.022, 0.018), arteryColour(0.42, 0.06, 0.04);
    const Eigen::Vector3d discColour(0.85, 0.50, 0.33), cupColour(0.95, 0.80, 0.62);
    tbb::parallel_for(
        tbb::blocked_range<int>(0, size, 16), [&](const tbb::blocked_range<int>& rows) {
            for (int j = rows.begin(); j < rows.end(); ++j)
                for (int i = 0; i < size; ++i) {
                    const Eigen::Vector2d x = mmOf(i, j);
                    const double r = x.norm();
                    // The tigroid pattern where the pigment lets the choroid's vessels show.
                    Eigen::Vector3d c = choroid * (1.0 + spec.choroidTexture * 0.25 *
                                                             (tigroid(x, spec.seed) - 0.5) * 2.0);
                    // Macular pigment: the macula darker, most at the fovea; the foveola's reflex.
                    const double sMac = a.maculaDiameterMm / 4, sFov = a.foveaDiameterMm / 4;
                    c *= 1.0 - 0.30 * std::exp(-(r * r) / (2 * sMac * sMac)) -
                         0.20 * std::exp(-(r * r) / (2 * sFov * sFov));
                    c += Eigen::Vector3d::Constant(0.25 * std::exp(-std::pow(r / 0.03, 2)));
                    // The disc, its pale cup at the centre.
                    const Eigen::Vector2d e = (x - a.discMm).cwiseQuotient(a.discRadiiMm);
                    const double inDisc = 1.0 - smoothstep(0.9, 1.05, e.norm());
                    const double inCup = 1.0 - smoothstep(0.7, 1.1, e.norm() / a.cupToDisc);
                    c += inDisc * (discColour - c);
                    c += inCup * (cupColour - c);
                    const std::size_t at = std::size_t(j) * std::size_t(size) + std::size_t(i);
                    c += vein[at] * (veinColour - c);
                    c += artery[at] * (arteryColour - c);
                    c += 0.5 * reflex[at] * (Eigen::Vector3d(0.75, 0.32, 0.22) - c);
                    for (int k = 0; k < 3; ++k)
                        img.rgba[at * 4 + std::size_t(k)] =
                            std::uint8_t(std::lround(255.0f * linearToSrgb(float(c[k]))));
                }
        });
    return img;
}

}  // namespace vitreo
