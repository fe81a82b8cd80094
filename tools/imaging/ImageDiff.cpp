// Image comparison: decoding, idiff-style numeric metrics, SSIM, LDR-FLIP, diff images and the
// file/folder drivers. Written from the published descriptions (idiff's documentation, Wang et
// al. 2004, Andersson et al. 2020); no code taken from OpenImageIO or NVIDIA's FLIP.
#include "tools/ImageDiff.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <system_error>

#include "tools/AtomicFile.h"
#include "tools/Error.h"

namespace fs = std::filesystem;

namespace vitreo::diff {

namespace {

constexpr double kPi = 3.14159265358979323846;

std::string quoted(const fs::path& p) {
    return "'" + p.string() + "'";
}

std::string shapeName(int channels) {
    switch (channels) {
        case 1:
            return "gray";
        case 2:
            return "gray+alpha";
        case 3:
            return "RGB";
        case 4:
            return "RGBA";
        default:
            return std::to_string(channels) + " channels";
    }
}

// OpenCV keeps colour as B, G, R(, A); this module as R, G, B(, A).
cv::Mat swapRedBlue(const cv::Mat& m) {
    cv::Mat out;
    if (m.channels() == 3)
        cv::cvtColor(m, out, cv::COLOR_BGR2RGB);
    else if (m.channels() == 4)
        cv::cvtColor(m, out, cv::COLOR_BGRA2RGBA);
    else
        out = m;
    return out;
}

std::vector<unsigned char> encodeMat(const cv::Mat& bgr) {
    std::vector<unsigned char> bytes;
    if (!cv::imencode(".png", bgr, bytes)) throw IoError("cannot encode a PNG image");
    return bytes;
}

// ---------------------------------------------------------------------------------------------
// SSIM (Wang, Bovik, Sheikh, Simoncelli 2004, "Image quality assessment: from error visibility
// to structural similarity"): per pixel, with Gaussian-weighted local means, variances and
// covariance,
//   SSIM = (2 mu_a mu_b + C1)(2 sigma_ab + C2) / ((mu_a^2 + mu_b^2 + C1)(sigma_a^2 + sigma_b^2 +
//   C2))
// C1 = (K1 L)^2, C2 = (K2 L)^2, K1 = 0.01, K2 = 0.03, L = 1 for values in [0, 1].

cv::Mat gaussianKernel(int radius, double sigma) {
    cv::Mat k(2 * radius + 1, 1, CV_32F);
    double sum = 0;
    for (int i = -radius; i <= radius; ++i) sum += std::exp(-(i * i) / (2 * sigma * sigma));
    for (int i = -radius; i <= radius; ++i)
        k.at<float>(i + radius) =
            static_cast<float>(std::exp(-(i * i) / (2 * sigma * sigma)) / sum);
    return k;
}

cv::Mat separable(const cv::Mat& src, const cv::Mat& kx, const cv::Mat& ky) {
    cv::Mat dst;
    cv::sepFilter2D(src, dst, CV_32F, kx, ky, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
    return dst;
}

// ---------------------------------------------------------------------------------------------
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

double linearFromSrgb(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

// Exact for 8- and 16-bit inputs (k / 255 == 257 k / 65535).
const std::vector<float>& linearLut() {
    static const std::vector<float> lut = [] {
        std::vector<float> t(65536);
        for (int i = 0; i < 65536; ++i) t[i] = static_cast<float>(linearFromSrgb(i / 65535.0));
        return t;
    }();
    return lut;
}

float linearise(float v) {
    const float scaled = v * 65535.0f;
    const float rounded = std::round(scaled);
    if (v >= 0.0f && v <= 1.0f && std::abs(scaled - rounded) < 1e-3f)
        return linearLut()[static_cast<int>(rounded)];
    return static_cast<float>(linearFromSrgb(std::clamp(v, 0.0f, 1.0f)));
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

void requireSameShape(const Image& a, const Image& b) {
    if (a.width != b.width || a.height != b.height || a.channels != b.channels || a.width <= 0 ||
        a.height <= 0)
        throw std::invalid_argument("image diff: images differ in shape (" +
                                    std::to_string(a.width) + "x" + std::to_string(a.height) + "x" +
                                    std::to_string(a.channels) + " vs " + std::to_string(b.width) +
                                    "x" + std::to_string(b.height) + "x" +
                                    std::to_string(b.channels) + ")");
}

// The colour planes of an image as CV_32F matrices (views would need stride tricks; copies are
// cheap next to the filtering).
std::vector<cv::Mat> colourPlanes(const Image& img) {
    std::vector<cv::Mat> planes;
    for (int c = 0; c < img.colourChannels(); ++c) {
        cv::Mat m(img.height, img.width, CV_32F);
        for (int y = 0; y < img.height; ++y) {
            float* row = m.ptr<float>(y);
            for (int x = 0; x < img.width; ++x) row[x] = img.at(x, y, c);
        }
        planes.push_back(m);
    }
    return planes;
}

std::vector<unsigned char> renderDiff(const Image& ref, const Image& test,
                                      const std::vector<float>& flipMap,
                                      const DiffOutputs& outputs) {
    const int w = ref.width, h = ref.height;
    if (outputs.style == DiffStyle::Flip) {
        cv::Mat u8(h, w, CV_8U);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                u8.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(
                    std::clamp(flipMap[static_cast<std::size_t>(y) * w + x], 0.0f, 1.0f) * 255));
        cv::Mat bgr;
        cv::applyColorMap(u8, bgr, cv::COLORMAP_MAGMA);
        return encodeMat(bgr);
    }
    const int nc = ref.colourChannels();
    std::vector<std::uint8_t> values(static_cast<std::size_t>(w) * h * nc);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < nc; ++c) {
                const double d = std::abs(ref.at(x, y, c) - test.at(x, y, c)) * outputs.absScale;
                values[(static_cast<std::size_t>(y) * w + x) * nc + c] =
                    static_cast<std::uint8_t>(std::lround(std::clamp(d, 0.0, 1.0) * 255));
            }
    return encodePng(w, h, nc, values);
}

bool isPng(const fs::directory_entry& e) {
    if (!e.is_regular_file()) return false;
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') return false;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    return ext == ".png";
}

std::set<std::string> listPngs(const fs::path& dir) {
    std::set<std::string> names;
    std::error_code ec;
    fs::directory_iterator it(dir, ec), end;
    if (ec) throw IoError("cannot list folder " + quoted(dir) + ": " + ec.message());
    for (; it != end; it.increment(ec)) {
        if (ec) throw IoError("cannot list folder " + quoted(dir) + ": " + ec.message());
        if (isPng(*it)) names.insert(it->path().filename().string());
    }
    return names;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* toString(Verdict v) {
    switch (v) {
        case Verdict::Pass:
            return "pass";
        case Verdict::Warn:
            return "warn";
        case Verdict::Fail:
            return "fail";
        case Verdict::Mismatch:
            return "mismatch";
        case Verdict::Unreadable:
            return "unreadable";
    }
    return "?";
}

Image decodeImage(std::span<const unsigned char> bytes, const std::string& name) {
    if (bytes.empty()) throw IoError("cannot read image '" + name + "': the file is empty");
    const cv::Mat raw(1, static_cast<int>(bytes.size()), CV_8U,
                      const_cast<unsigned char*>(bytes.data()));
    cv::Mat m;
    try {
        m = cv::imdecode(raw, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
        m.release();
    }
    if (m.empty() || m.dims != 2 || m.channels() < 1 || m.channels() > 4)
        throw IoError("cannot read image '" + name + "': not a decodable image");
    m = swapRedBlue(m);
    Image img;
    img.width = m.cols;
    img.height = m.rows;
    img.channels = m.channels();
    double scale = 1.0;
    switch (m.depth()) {
        case CV_8U:
            img.bitDepth = 8, scale = 1.0 / 255.0;
            break;
        case CV_16U:
            img.bitDepth = 16, scale = 1.0 / 65535.0;
            break;
        case CV_32F:
            img.bitDepth = 32;
            break;
        default:
            throw IoError("cannot read image '" + name + "': unsupported sample type");
    }
    cv::Mat f;
    m.convertTo(f, CV_MAKETYPE(CV_32F, img.channels), scale);
    img.values.resize(static_cast<std::size_t>(img.width) * img.height * img.channels);
    for (int y = 0; y < img.height; ++y)
        std::memcpy(img.values.data() + static_cast<std::size_t>(y) * img.width * img.channels,
                    f.ptr<float>(y), sizeof(float) * img.width * img.channels);
    return img;
}

Image readImage(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        std::error_code ec;
        const bool exists = fs::exists(file, ec);
        throw IoError("cannot read image " + quoted(file) + ": " +
                      (exists ? std::string(std::strerror(errno)) : "no such file"));
    }
    if (fs::is_directory(file)) throw IoError("cannot read image " + quoted(file) + ": a folder");
    std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    if (in.bad()) throw IoError("cannot read image " + quoted(file) + ": read error");
    return decodeImage(bytes, file.string());
}

std::vector<unsigned char> encodePng(int width, int height, int channels,
                                     std::span<const std::uint8_t> values) {
    if (channels < 1 || channels > 4 ||
        values.size() != static_cast<std::size_t>(width) * height * channels)
        throw std::invalid_argument("encodePng: size does not match the values");
    const cv::Mat rgb(height, width, CV_MAKETYPE(CV_8U, channels),
                      const_cast<std::uint8_t*>(values.data()));
    cv::Mat bgr;
    if (channels == 3)
        cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    else if (channels == 4)
        cv::cvtColor(rgb, bgr, cv::COLOR_RGBA2BGRA);
    else
        bgr = rgb;
    return encodeMat(bgr);
}

void writeFileAtomically(const fs::path& file, std::span<const unsigned char> bytes) {
    std::error_code ec;
    const fs::path dir = file.parent_path();
    if (!dir.empty()) fs::create_directories(dir, ec);
    if (ec) throw IoError("cannot create folder " + quoted(dir) + ": " + ec.message());
    // The project's one atomic-write mechanism (tools/AtomicFile.h).
    vitreo::writeAtomically(file, [&](const fs::path& tmp) {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw IoError("cannot write " + quoted(tmp) + ": " + std::strerror(errno));
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
        out.close();
        if (!out) throw IoError("cannot write " + quoted(file) + ": write error");
    });
}

double ssimPlane(const float* a, const float* b, int width, int height) {
    // Smaller images get the largest window that fits, with the same sigma.
    const int r = std::max(0, std::min(5, (std::min(width, height) - 1) / 2));
    const cv::Mat k = gaussianKernel(r, 1.5);
    const cv::Mat A(height, width, CV_32F, const_cast<float*>(a));
    const cv::Mat B(height, width, CV_32F, const_cast<float*>(b));
    const cv::Mat muA = separable(A, k, k), muB = separable(B, k, k);
    const cv::Mat aa = separable(A.mul(A), k, k), bb = separable(B.mul(B), k, k),
                  ab = separable(A.mul(B), k, k);
    constexpr double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    double total = 0;
    for (int y = r; y < height - r; ++y) {
        double row = 0;
        const float *ma = muA.ptr<float>(y), *mb = muB.ptr<float>(y), *saa = aa.ptr<float>(y),
                    *sbb = bb.ptr<float>(y), *sab = ab.ptr<float>(y);
        for (int x = r; x < width - r; ++x) {
            const double mua = ma[x], mub = mb[x];
            const double varA = saa[x] - mua * mua, varB = sbb[x] - mub * mub,
                         cov = sab[x] - mua * mub;
            row += ((2 * mua * mub + c1) * (2 * cov + c2)) /
                   ((mua * mua + mub * mub + c1) * (varA + varB + c2));
        }
        total += row;
    }
    const double count = static_cast<double>(width - 2 * r) * (height - 2 * r);
    return total / count;
}

double ssim(const Image& a, const Image& b) {
    requireSameShape(a, b);
    const std::vector<cv::Mat> pa = colourPlanes(a), pb = colourPlanes(b);
    double sum = 0;
    for (std::size_t c = 0; c < pa.size(); ++c)
        sum += ssimPlane(pa[c].ptr<float>(), pb[c].ptr<float>(), a.width, a.height);
    return sum / static_cast<double>(pa.size());
}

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

Metrics compareImages(const Image& ref, const Image& test, const Thresholds& thresholds,
                      std::vector<float>* flipMap, const FlipViewing& viewing) {
    requireSameShape(ref, test);
    Metrics m;
    const int w = ref.width, h = ref.height, n = ref.channels;
    m.pixels = static_cast<std::int64_t>(w) * h;
    double sum = 0, sumSq = 0;
    for (int y = 0; y < h; ++y) {
        double rowSum = 0, rowSq = 0;
        const float* a = ref.values.data() + static_cast<std::size_t>(y) * w * n;
        const float* b = test.values.data() + static_cast<std::size_t>(y) * w * n;
        for (int x = 0; x < w; ++x) {
            bool failed = false, warned = false;
            for (int c = 0; c < n; ++c) {
                const double d = std::abs(static_cast<double>(a[x * n + c]) - b[x * n + c]);
                rowSum += d;
                rowSq += d * d;
                if (d > m.maxError) m.maxError = d, m.maxX = x, m.maxY = y, m.maxChannel = c;
                failed |= d > thresholds.fail;
                warned |= d > thresholds.warn;
            }
            m.failPixels += failed;
            m.warnPixels += warned;
        }
        sum += rowSum;
        sumSq += rowSq;
    }
    const double values = static_cast<double>(m.pixels) * n;
    m.meanError = sum / values;
    m.rmsError = std::sqrt(sumSq / values);
    m.psnr =
        m.rmsError > 0 ? 20 * std::log10(1 / m.rmsError) : std::numeric_limits<double>::infinity();
    m.ssim = ssim(ref, test);

    std::vector<float> map = flipErrorMap(ref, test, viewing);
    double flipSum = 0;
    for (int y = 0; y < h; ++y) {
        double row = 0;
        for (int x = 0; x < w; ++x) row += map[static_cast<std::size_t>(y) * w + x];
        flipSum += row;
    }
    m.flip = flipSum / static_cast<double>(m.pixels);
    if (flipMap) *flipMap = std::move(map);
    return m;
}

Verdict judge(const Metrics& m, const Thresholds& t) {
    const double n = static_cast<double>(m.pixels);
    if (m.failPixels > t.failPercent / 100.0 * n || m.maxError > t.hardFail) return Verdict::Fail;
    if (m.warnPixels > t.warnPercent / 100.0 * n || m.maxError > t.hardWarn) return Verdict::Warn;
    return Verdict::Pass;
}

Verdict DiffResult::verdict() const {
    Verdict worst = Verdict::Pass;
    for (const FrameResult& f : frames) worst = std::max(worst, f.verdict);
    return worst;
}

FrameResult compareFiles(const fs::path& ref, const fs::path& test, const Thresholds& thresholds,
                         const DiffOutputs& outputs) {
    FrameResult r;
    r.name = test.filename().string();
    r.reference = ref;
    r.test = test;
    Image a, b;
    try {
        a = readImage(ref);
        r.width = a.width, r.height = a.height, r.channels = a.channels, r.bitDepth = a.bitDepth;
        b = readImage(test);
    } catch (const IoError& e) {
        r.verdict = Verdict::Unreadable;
        r.message = e.what();
        return r;
    }
    if (a.width != b.width || a.height != b.height) {
        r.verdict = Verdict::Mismatch;
        r.message = "size mismatch: reference " + std::to_string(a.width) + "x" +
                    std::to_string(a.height) + ", test " + std::to_string(b.width) + "x" +
                    std::to_string(b.height);
        return r;
    }
    if (a.channels != b.channels) {
        r.verdict = Verdict::Mismatch;
        r.message = "channel mismatch: reference " + shapeName(a.channels) + ", test " +
                    shapeName(b.channels);
        return r;
    }
    std::vector<float> flipMap;
    r.metrics = compareImages(a, b, thresholds, &flipMap);
    r.verdict = judge(*r.metrics, thresholds);
    if (!outputs.diffImages.empty() || outputs.keepDiffPng) {
        std::vector<unsigned char> png = renderDiff(a, b, flipMap, outputs);
        if (!outputs.diffImages.empty()) {
            writeFileAtomically(outputs.diffImages, png);
            r.diffImage = outputs.diffImages;
        }
        if (outputs.keepDiffPng) r.diffPng = std::move(png);
    }
    return r;
}

DiffResult compareFolders(const fs::path& ref, const fs::path& test, const Thresholds& thresholds,
                          const DiffOutputs& outputs) {
    DiffResult result;
    result.reference = ref;
    result.test = test;
    result.thresholds = thresholds;
    const std::set<std::string> refNames = listPngs(ref), testNames = listPngs(test);
    std::set<std::string> all = refNames;
    all.insert(testNames.begin(), testNames.end());
    const std::vector<std::string> names(all.begin(), all.end());
    if (!outputs.diffImages.empty()) {
        std::error_code ec;
        fs::create_directories(outputs.diffImages, ec);
        if (ec)
            throw IoError("cannot create folder " + quoted(outputs.diffImages) + ": " +
                          ec.message());
    }
    result.frames.resize(names.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, names.size(), 1),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              const std::string& name = names[i];
                              FrameResult& f = result.frames[i];
                              if (!refNames.count(name) || !testNames.count(name)) {
                                  const bool inRef = refNames.count(name) != 0;
                                  f.name = name;
                                  (inRef ? f.reference : f.test) = (inRef ? ref : test) / name;
                                  f.verdict = Verdict::Fail;
                                  f.message = "frame " + name + " is missing in the " +
                                              (inRef ? "test folder " + quoted(test)
                                                     : "reference folder " + quoted(ref));
                                  continue;
                              }
                              DiffOutputs o = outputs;
                              if (!o.diffImages.empty()) o.diffImages /= name;
                              f = compareFiles(ref / name, test / name, thresholds, o);
                          }
                      });
    return result;
}

DiffResult comparePaths(const fs::path& ref, const fs::path& test, const Thresholds& thresholds,
                        const DiffOutputs& outputs) {
    std::error_code ec;
    const bool refDir = fs::is_directory(ref, ec), testDir = fs::is_directory(test, ec);
    if (refDir && testDir) return compareFolders(ref, test, thresholds, outputs);
    DiffResult result;
    result.reference = ref;
    result.test = test;
    result.thresholds = thresholds;
    const fs::path refFile = refDir ? ref / test.filename() : ref;
    const fs::path testFile = testDir ? test / ref.filename() : test;
    result.frames.push_back(compareFiles(refFile, testFile, thresholds, outputs));
    return result;
}

}  // namespace vitreo::diff
