// LDR-FLIP (Andersson, Nilsson, Akenine-Moeller, Oskarsson, Astroem, Fairchild 2020, "FLIP: A
// Difference Evaluator for Alternating Images", Proc. ACM CGIT 3(2)):
//  colour:  sRGB -> linear RGB -> XYZ -> YCxCz (linearised CIELAB); each opponent channel is
//           filtered by its contrast sensitivity function, a sum of Gaussians in visual degrees
//           S(x) = sum_k a_k sqrt(pi / b_k) exp(-pi^2 x^2 / b_k), normalised to sum 1;
//           back to linear RGB, clamped to [0, 1], to CIELAB with the Hunt adjustment
//           (a, b scaled by 0.01 L); HyAB distance |dL| + ||(da, db)||, raised to q_c = 0.7 and
//           compressed with p_c = 0.4, p_t = 0.95 against the green-blue distance c_max.
//  features: on the achromatic channel (Y / Yn, i.e. (Y' + 16) / 116), first and second
//           derivatives of a Gaussian with sigma = 0.5 * 0.082 degrees, positive weights
//           normalised to 1 and negative weights to -1; the feature difference is
//           (max(|d edge magnitude|, |d point magnitude|) / sqrt 2)^(q_f = 0.5).
//  result:  FLIP = colour difference ^ (1 - feature difference), per pixel in [0, 1].
// Written from the paper's description; no code taken from NVIDIA's FLIP.
#include "tools/imaging/Flip.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "tools/imaging/Srgb.h"
#include "tools/imaging/impl/Filtering.h"

namespace vitreo::diff {

namespace {

using impl::gaussianKernel;
using impl::separable;

constexpr double kPi = 3.14159265358979323846;

// sRGB primaries, D65 (IEC 61966-2-1).
constexpr double kXyzFromRgb[3][3] = {{0.4124564, 0.3575761, 0.1804375},
                                      {0.2126729, 0.7151522, 0.0721750},
                                      {0.0193339, 0.1191920, 0.9503041}};
constexpr double kRgbFromXyz[3][3] = {{3.2404542, -1.5371385, -0.4985314},
                                      {-0.9692660, 1.8760108, 0.0415560},
                                      {0.0556434, -0.2040259, 1.0572252}};
// The reference white: XYZ of linear RGB (1, 1, 1).
constexpr double kWhite[3] = {kXyzFromRgb[0][0] + kXyzFromRgb[0][1] + kXyzFromRgb[0][2],
                              kXyzFromRgb[1][0] + kXyzFromRgb[1][1] + kXyzFromRgb[1][2],
                              kXyzFromRgb[2][0] + kXyzFromRgb[2][1] + kXyzFromRgb[2][2]};

// The table is exact for 8- and 16-bit inputs (tools/imaging/Srgb.h); other values (from float
// files) are converted directly.
float linearise(float v) {
    const float scaled = v * 65535.0f;
    const float rounded = std::round(scaled);
    if (v >= 0.0f && v <= 1.0f && std::abs(scaled - rounded) < 1e-3f)
        return srgbToLinearTable()[static_cast<std::size_t>(rounded)];
    return static_cast<float>(srgbToLinear(std::clamp(v, 0.0f, 1.0f)));
}

double labF(double t) {
    constexpr double d = 6.0 / 29.0;
    // Single precision: cbrt and pow dominate FLIP's cost, and float is ample for a metric.
    return t > d * d * d ? std::cbrt(static_cast<float>(t)) : t / (3 * d * d) + 4.0 / 29.0;
}

struct Lab {
    double l, a, b;
};

// Linear RGB -> CIELAB with the Hunt adjustment.
Lab huntLab(double r, double g, double b) {
    double xyz[3];
    for (int i = 0; i < 3; ++i)
        xyz[i] = kXyzFromRgb[i][0] * r + kXyzFromRgb[i][1] * g + kXyzFromRgb[i][2] * b;
    const double fx = labF(xyz[0] / kWhite[0]), fy = labF(xyz[1] / kWhite[1]),
                 fz = labF(xyz[2] / kWhite[2]);
    const double l = 116 * fy - 16;
    return {l, 0.01 * l * 500 * (fx - fy), 0.01 * l * 200 * (fy - fz)};
}

double hyab(const Lab& p, const Lab& q) {
    return std::abs(p.l - q.l) + std::sqrt((p.a - q.a) * (p.a - q.a) + (p.b - q.b) * (p.b - q.b));
}

struct Opponent {
    cv::Mat y, cx, cz;  // YCxCz: Y' = 116 Y/Yn - 16, Cx = 500 (X/Xn - Y/Yn), Cz = 200 (Y/Yn - Z/Zn)
    cv::Mat luminance;  // Y / Yn, the feature detectors' input
};

Opponent toOpponent(const Image& img) {
    const int w = img.width, h = img.height, n = img.channels;
    const bool gray = img.colourChannels() == 1;
    Opponent o;
    o.y.create(h, w, CV_32F);
    o.cx.create(h, w, CV_32F);
    o.cz.create(h, w, CV_32F);
    o.luminance.create(h, w, CV_32F);
    for (int y = 0; y < h; ++y) {
        const float* p = img.values.data() + static_cast<std::size_t>(y) * w * n;
        float *oy = o.y.ptr<float>(y), *ox = o.cx.ptr<float>(y), *oz = o.cz.ptr<float>(y),
              *ol = o.luminance.ptr<float>(y);
        for (int x = 0; x < w; ++x, p += n) {
            const double r = linearise(p[0]);
            const double g = gray ? r : linearise(p[1]);
            const double b = gray ? r : linearise(p[2]);
            double xyz[3];
            for (int i = 0; i < 3; ++i)
                xyz[i] = (kXyzFromRgb[i][0] * r + kXyzFromRgb[i][1] * g + kXyzFromRgb[i][2] * b) /
                         kWhite[i];
            oy[x] = static_cast<float>(116 * xyz[1] - 16);
            ox[x] = static_cast<float>(500 * (xyz[0] - xyz[1]));
            oz[x] = static_cast<float>(200 * (xyz[1] - xyz[2]));
            ol[x] = static_cast<float>(xyz[1]);
        }
    }
    return o;
}

struct CsfTerm {
    double a, b;
};
// FLIP's contrast sensitivity functions, as sums of Gaussians (a, b per term).
const std::vector<CsfTerm> kCsfAchromatic = {{1.0, 0.0047}};
const std::vector<CsfTerm> kCsfRedGreen = {{1.0, 0.0053}};
const std::vector<CsfTerm> kCsfBlueYellow = {{34.1, 0.04}, {13.5, 0.025}};

// One filter radius for all three channels, from the widest Gaussian: 3 standard deviations.
int csfRadius(double ppd) {
    const double bMax = 0.04;
    return static_cast<int>(std::ceil(3.0 * std::sqrt(bMax / (2 * kPi * kPi)) * ppd));
}

// The 2D filter is sum_k w_k g_k(x) g_k(y) with w_k = a_k sqrt(pi / b_k), normalised to sum 1;
// each term is separable, so the plane is filtered term by term.
cv::Mat filterCsf(const cv::Mat& plane, const std::vector<CsfTerm>& terms, double ppd) {
    const int r = csfRadius(ppd);
    std::vector<cv::Mat> kernels;
    std::vector<double> weights;
    double total = 0;
    for (const CsfTerm& t : terms) {
        cv::Mat k(2 * r + 1, 1, CV_32F);
        double sum = 0;
        for (int i = -r; i <= r; ++i) {
            const double deg = i / ppd;
            const double v = std::exp(-kPi * kPi * deg * deg / t.b);
            k.at<float>(i + r) = static_cast<float>(v);
            sum += v;
        }
        k /= sum;
        const double wk = t.a * std::sqrt(kPi / t.b) * sum * sum;
        kernels.push_back(k);
        weights.push_back(wk);
        total += wk;
    }
    cv::Mat out = separable(plane, kernels[0], kernels[0]) * (weights[0] / total);
    for (std::size_t k = 1; k < kernels.size(); ++k)
        cv::scaleAdd(separable(plane, kernels[k], kernels[k]), weights[k] / total, out, out);
    return out;
}

struct FeatureKernels {
    cv::Mat gauss, edge, point;
};

FeatureKernels featureKernels(double ppd) {
    const double sigma = 0.5 * 0.082 * ppd;
    const int r = static_cast<int>(std::ceil(3 * sigma));
    FeatureKernels fk;
    fk.gauss = gaussianKernel(r, sigma);
    fk.edge.create(2 * r + 1, 1, CV_32F);
    fk.point.create(2 * r + 1, 1, CV_32F);
    double edgePos = 0, pointPos = 0, pointNeg = 0;
    std::vector<double> e(2 * r + 1), p(2 * r + 1);
    for (int i = -r; i <= r; ++i) {
        const double g = std::exp(-(i * i) / (2 * sigma * sigma));
        e[i + r] = -i * g;
        p[i + r] = (i * i / (sigma * sigma) - 1) * g;
        if (e[i + r] > 0) edgePos += e[i + r];
        (p[i + r] > 0 ? pointPos : pointNeg) += p[i + r];
    }
    for (int i = 0; i <= 2 * r; ++i) {
        fk.edge.at<float>(i) = static_cast<float>(e[i] / edgePos);
        fk.point.at<float>(i) = static_cast<float>(p[i] > 0 ? p[i] / pointPos : p[i] / -pointNeg);
    }
    return fk;
}

struct Features {
    cv::Mat edge, point;  // magnitudes
};

Features features(const cv::Mat& luminance, const FeatureKernels& fk) {
    Features f;
    cv::magnitude(separable(luminance, fk.edge, fk.gauss), separable(luminance, fk.gauss, fk.edge),
                  f.edge);
    cv::magnitude(separable(luminance, fk.point, fk.gauss),
                  separable(luminance, fk.gauss, fk.point), f.point);
    return f;
}

// The filtered opponent colour back to linear RGB, clamped, then to Hunt-adjusted CIELAB.
Lab filteredLab(float yPrime, float cx, float cz) {
    const double yr = (yPrime + 16.0) / 116.0;
    const double xyz[3] = {kWhite[0] * (cx / 500.0 + yr), kWhite[1] * yr,
                           kWhite[2] * (yr - cz / 200.0)};
    double rgb[3];
    for (int i = 0; i < 3; ++i)
        rgb[i] = std::clamp(
            kRgbFromXyz[i][0] * xyz[0] + kRgbFromXyz[i][1] * xyz[1] + kRgbFromXyz[i][2] * xyz[2],
            0.0, 1.0);
    return huntLab(rgb[0], rgb[1], rgb[2]);
}

}  // namespace

std::vector<float> flipErrorMap(const Image& ref, const Image& test, const FlipViewing& viewing) {
    requireSameShape(ref, test);
    const double ppd = viewing.pixelsPerDegree;
    const int w = ref.width, h = ref.height;
    const Opponent oRef = toOpponent(ref), oTest = toOpponent(test);

    struct Filtered {
        cv::Mat y, cx, cz;
    };
    auto filter = [&](const Opponent& o) {
        return Filtered{filterCsf(o.y, kCsfAchromatic, ppd), filterCsf(o.cx, kCsfRedGreen, ppd),
                        filterCsf(o.cz, kCsfBlueYellow, ppd)};
    };
    const Filtered fRef = filter(oRef), fTest = filter(oTest);
    const FeatureKernels fk = featureKernels(ppd);
    const Features eRef = features(oRef.luminance, fk), eTest = features(oTest.luminance, fk);

    constexpr double qc = 0.7, pc = 0.4, pt = 0.95;
    static const double cMax = std::pow(hyab(huntLab(0, 1, 0), huntLab(0, 0, 1)), qc);
    std::vector<float> map(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y) {
        const float *ry = fRef.y.ptr<float>(y), *rx = fRef.cx.ptr<float>(y),
                    *rz = fRef.cz.ptr<float>(y);
        const float *ty = fTest.y.ptr<float>(y), *tx = fTest.cx.ptr<float>(y),
                    *tz = fTest.cz.ptr<float>(y);
        const float *re = eRef.edge.ptr<float>(y), *rp = eRef.point.ptr<float>(y);
        const float *te = eTest.edge.ptr<float>(y), *tp = eTest.point.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
            const double de = std::pow(static_cast<float>(hyab(filteredLab(ry[x], rx[x], rz[x]),
                                                               filteredLab(ty[x], tx[x], tz[x]))),
                                       static_cast<float>(qc));
            const double colour = de < pc * cMax
                                      ? pt / (pc * cMax) * de
                                      : pt + (de - pc * cMax) / (cMax - pc * cMax) * (1 - pt);
            // q_f = 0.5: a square root.
            const double feature = std::sqrt(
                std::max(std::abs(re[x] - te[x]), std::abs(rp[x] - tp[x])) / std::sqrt(2.0));
            map[static_cast<std::size_t>(y) * w + x] =
                colour <= 0 ? 0.0f
                            : std::pow(static_cast<float>(std::min(colour, 1.0)),
                                       static_cast<float>(1 - feature));
        }
    }
    return map;
}

}  // namespace vitreo::diff
