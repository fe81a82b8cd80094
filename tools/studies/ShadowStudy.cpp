#include "tools/ShadowStudy.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "tools/Cli.h"
#include "tools/Error.h"
#include "tools/EyeModel.h"
#include "tools/Vitrectomy.h"
#include "tools/VitreousField.h"

namespace vitreo {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = std::numbers::pi / 180.0;

const std::array<StudyParamInfo, kStudyParamCount> kParams{{
    {StudyParam::TipHeight, "tip_height", "mm",
     "height of the vitrector's tip above the posterior pole, along the retina's normal"},
    {StudyParam::LampDistance, "lamp_distance", "mm",
     "distance from the lamp to the retina point it aims at"},
    {StudyParam::LampAngle, "lamp_angle", "deg",
     "angle between the lamp's offset from its aim and the retina's normal there"},
    {StudyParam::ConeAngle, "cone_angle", "deg", "full angle of the lamp's cone"},
    {StudyParam::SourceSize, "source_size", "mm", "diameter of the lamp (fibre end)"},
    {StudyParam::Gauge, "gauge", "G", "needle gauge of the vitrector (18-30)"},
    {StudyParam::Density, "density", "", "scale of the gel's extinction (0: no gel)"},
}};

// Outer diameters (mm): eye.md for 20, 23, 25 and 27G, the Stubs table for the others.
const std::array<std::pair<int, double>, 13> kGauges{{{18, 1.270},
                                                      {19, 1.067},
                                                      {20, 0.900},
                                                      {21, 0.819},
                                                      {22, 0.718},
                                                      {23, 0.600},
                                                      {24, 0.566},
                                                      {25, 0.500},
                                                      {26, 0.464},
                                                      {27, 0.400},
                                                      {28, 0.362},
                                                      {29, 0.337},
                                                      {30, 0.312}}};

std::string fmt(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

// Values from a range are rounded to 1e-9 so 0.1 steps print as written.
double tidy(double v) {
    return std::round(v * 1e9) / 1e9;
}

std::string describe(const StudyConfig& c, const StudySetup& s) {
    std::string out = "configuration " + std::to_string(c.index) + " (";
    bool first = true;
    for (const StudyParamInfo& p : kParams) {
        const double v = at(c.values, p.param), d = at(s.defaults, p.param);
        if (std::abs(v - d) < 1e-12 && p.param != StudyParam::TipHeight) continue;
        out += (first ? "" : ", ") + std::string(p.name) + "=" + fmt(v);
        first = false;
    }
    return out + ")";
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& n) {
    const Eigen::Vector3d helper =
        std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    return n.cross(helper).normalized();
}

std::vector<cv::Point2f> hullOf(const std::vector<Eigen::Vector2d>& pts) {
    std::vector<cv::Point2f> in, out;
    in.reserve(pts.size());
    for (const Eigen::Vector2d& p : pts) in.emplace_back(float(p.x()), float(p.y()));
    if (in.size() >= 3) cv::convexHull(in, out);
    return out.size() >= 3 ? out : in;
}

bool inside(const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p) {
    return poly.size() >= 3 &&
           cv::pointPolygonTest(poly, cv::Point2f(float(p.x()), float(p.y())), false) >= 0;
}

// The closest point of a polygon's outline to p.
Eigen::Vector2d closestOnOutline(const std::vector<cv::Point2f>& poly, const Eigen::Vector2d& p) {
    Eigen::Vector2d best = p;
    double bestD = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d a(poly[i].x, poly[i].y);
        const Eigen::Vector2d b(poly[(i + 1) % poly.size()].x, poly[(i + 1) % poly.size()].y);
        const Eigen::Vector2d ab = b - a;
        const double t =
            ab.squaredNorm() > 0 ? std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
        const Eigen::Vector2d q = a + t * ab;
        if ((q - p).norm() < bestD) {
            bestD = (q - p).norm();
            best = q;
        }
    }
    return best;
}

struct Pair {
    Eigen::Vector2d a{0, 0}, b{0, 0};
    double distance = std::numeric_limits<double>::infinity();
};

// Closest pair between two convex polygons (0 when they overlap).
Pair polygonDistance(const std::vector<cv::Point2f>& p, const std::vector<cv::Point2f>& q) {
    Pair best;
    for (const cv::Point2f& v : p) {
        const Eigen::Vector2d a(v.x, v.y);
        if (inside(q, a)) return {a, a, 0.0};
        const Eigen::Vector2d b = closestOnOutline(q, a);
        if ((b - a).norm() < best.distance) best = {a, b, (b - a).norm()};
    }
    for (const cv::Point2f& v : q) {
        const Eigen::Vector2d b(v.x, v.y);
        if (inside(p, b)) return {b, b, 0.0};
        const Eigen::Vector2d a = closestOnOutline(p, b);
        if ((b - a).norm() < best.distance) best = {a, b, (b - a).norm()};
    }
    return best;
}

// The 10-90 % width of the outer edge of a shadow profile v(t) (lit = 1, NaN = not seen):
// normalised between its minimum and the lit level, from the minimum toward +t.
struct Edge {
    double width = kNaN, t10 = kNaN, t90 = kNaN, tMin = kNaN, vMin = kNaN;
};
Edge outerEdge(const std::vector<double>& t, const std::vector<double>& v) {
    Edge e;
    std::size_t iMin = v.size();
    for (std::size_t i = 0; i < v.size(); ++i)
        if (!std::isnan(v[i]) && (iMin == v.size() || v[i] < v[iMin])) iMin = i;
    if (iMin == v.size() || v[iMin] > 0.9) return e;
    e.tMin = t[iMin];
    e.vMin = v[iMin];
    auto level = [&](double frac, std::size_t from) -> std::pair<double, std::size_t> {
        const double target = e.vMin + frac * (1.0 - e.vMin);
        for (std::size_t i = from + 1; i < v.size(); ++i) {
            if (std::isnan(v[i]) || std::isnan(v[i - 1])) return {kNaN, i};
            if (v[i] >= target) {
                const double s = v[i] > v[i - 1] ? (target - v[i - 1]) / (v[i] - v[i - 1]) : 1.0;
                return {t[i - 1] + s * (t[i] - t[i - 1]), i - 1};
            }
        }
        return {kNaN, v.size()};
    };
    const auto [t10, i10] = level(0.1, iMin);
    if (std::isnan(t10)) return e;
    const auto [t90, i90] = level(0.9, i10);
    (void)i90;
    if (std::isnan(t90)) return e;
    e.t10 = t10;
    e.t90 = t90;
    e.width = t90 - t10;
    return e;
}

// sRGB 8 bit -> linear.
const std::array<float, 256>& srgbToLinear() {
    static const std::array<float, 256> lut = [] {
        std::array<float, 256> l{};
        for (int i = 0; i < 256; ++i) {
            const double c = i / 255.0;
            l[std::size_t(i)] =
                float(c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4));
        }
        return l;
    }();
    return lut;
}

// Linear luminance (Rec. 709) of an sRGB RGBA image, CV_32F.
cv::Mat luminance(const cv::Mat& rgba) {
    const auto& lut = srgbToLinear();
    cv::Mat y(rgba.size(), CV_32F);
    for (int r = 0; r < rgba.rows; ++r) {
        const cv::Vec4b* in = rgba.ptr<cv::Vec4b>(r);
        float* out = y.ptr<float>(r);
        for (int c = 0; c < rgba.cols; ++c)
            out[c] = 0.2126f * lut[in[c][0]] + 0.7152f * lut[in[c][1]] + 0.0722f * lut[in[c][2]];
    }
    return y;
}

// Bilinear sample of a CV_32F image at a continuous pixel position (centres at +0.5); NaN when a
// neighbour is NaN or outside.
double sample(const cv::Mat& img, const Eigen::Vector2d& p) {
    const double x = p.x() - 0.5, y = p.y() - 0.5;
    const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
    if (x0 < 0 || y0 < 0 || x0 + 1 >= img.cols || y0 + 1 >= img.rows) return kNaN;
    const double fx = x - x0, fy = y - y0;
    const float a = img.at<float>(y0, x0), b = img.at<float>(y0, x0 + 1);
    const float c = img.at<float>(y0 + 1, x0), d = img.at<float>(y0 + 1, x0 + 1);
    return (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * c + fx * d);
}

Eigen::Vector2d centreOf(int col, int row) {
    return {col + 0.5, row + 0.5};
}

// Labels the 8-connected components of `mask` into `labels` and returns the label of the
// component with a pixel nearest `point`, among those of at least 10 pixels (smaller ones are
// speckle), or 0 when there is none.
int nearestComponent(const cv::Mat& mask, const Eigen::Vector2d& point, cv::Mat& labels) {
    const int count = cv::connectedComponents(mask, labels, 8, CV_32S);
    std::vector<int> area(std::size_t(count), 0);
    for (int r = 0; r < labels.rows; ++r)
        for (int c = 0; c < labels.cols; ++c) ++area[std::size_t(labels.at<int>(r, c))];
    int nearest = 0;
    double distance = std::numeric_limits<double>::infinity();
    for (int r = 0; r < labels.rows; ++r)
        for (int c = 0; c < labels.cols; ++c) {
            const int l = labels.at<int>(r, c);
            if (l == 0 || area[std::size_t(l)] < 10) continue;
            const double d = (centreOf(c, r) - point).norm();
            if (d < distance) distance = d, nearest = l;
        }
    return nearest;
}

// The pixels of one connected component, and their principal axis.
struct Blob {
    std::vector<Eigen::Vector2d> pixels;
    Eigen::Vector2d mean{0, 0}, axis{1, 0};
};
Blob blobOf(const cv::Mat& labels, int label) {
    Blob b;
    for (int r = 0; r < labels.rows; ++r)
        for (int c = 0; c < labels.cols; ++c)
            if (labels.at<int>(r, c) == label) b.pixels.push_back(centreOf(c, r));
    if (b.pixels.empty()) return b;
    for (const auto& p : b.pixels) b.mean += p;
    b.mean /= double(b.pixels.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : b.pixels) cov += (p - b.mean) * (p - b.mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    b.axis = eig.eigenvectors().col(1).normalized();
    return b;
}

// The principal axis of the points within `radius` of `centre`.
Eigen::Vector2d localAxis(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& centre,
                          double radius, const Eigen::Vector2d& fallback) {
    Eigen::Vector2d mean(0, 0);
    int n = 0;
    for (const auto& p : pts)
        if ((p - centre).norm() <= radius) mean += p, ++n;
    if (n < 5) return fallback;
    mean /= n;
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const auto& p : pts)
        if ((p - centre).norm() <= radius) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    return eig.eigenvectors().col(1).normalized();
}

// The extreme point of `pts` along -dir (the end the direction points away from).
Eigen::Vector2d extreme(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& dir) {
    Eigen::Vector2d best = pts.front();
    for (const auto& p : pts)
        if (p.dot(dir) < best.dot(dir)) best = p;
    return best;
}

// Pixels of `mask` (CV_8U, non-zero = in) with a 4-neighbour outside it, within `radius` of c.
std::vector<Eigen::Vector2d> boundaryNear(const cv::Mat& mask, const Eigen::Vector2d& c,
                                          double radius) {
    std::vector<Eigen::Vector2d> out;
    const int r0 = std::max(0, int(c.y() - radius - 1)),
              r1 = std::min(mask.rows - 1, int(c.y() + radius + 1));
    const int c0 = std::max(0, int(c.x() - radius - 1)),
              c1 = std::min(mask.cols - 1, int(c.x() + radius + 1));
    auto in = [&](int r, int col) {
        return r >= 0 && col >= 0 && r < mask.rows && col < mask.cols && mask.at<uint8_t>(r, col);
    };
    for (int r = r0; r <= r1; ++r)
        for (int col = c0; col <= c1; ++col) {
            if (!in(r, col)) continue;
            if (in(r - 1, col) && in(r + 1, col) && in(r, col - 1) && in(r, col + 1)) continue;
            const Eigen::Vector2d p = centreOf(col, r);
            if ((p - c).norm() <= radius) out.push_back(p);
        }
    return out;
}

}  // namespace

// --- Parameters and sweeps ---------------------------------------------------------------------

const StudyParamInfo& studyParamInfo(StudyParam p) {
    return kParams[std::size_t(p)];
}

std::optional<StudyParam> findStudyParam(const std::string& name) {
    for (const StudyParamInfo& p : kParams)
        if (name == p.name) return p.param;
    return std::nullopt;
}

std::string studyParamNames() {
    std::string out;
    for (const StudyParamInfo& p : kParams) out += (out.empty() ? "" : ", ") + std::string(p.name);
    return out;
}

Sweep parseSweep(const std::string& text) {
    const std::string what = "--sweep " + text;
    const auto eq = text.find('=');
    if (eq == std::string::npos || eq == 0)
        throw UsageError(what + ": expected NAME=FROM:TO:STEP (or NAME=V1,V2,...)");
    const std::string name = text.substr(0, eq), spec = text.substr(eq + 1);
    const auto param = findStudyParam(name);
    if (!param)
        throw UsageError(what + ": unknown parameter '" + name + "' (known: " + studyParamNames() +
                         ")");
    Sweep s{*param, text, {}};
    if (spec.empty()) throw UsageError(what + ": empty range");
    auto number = [&](const std::string& t) { return ArgParser::toDouble(t, what, -1e6, 1e6); };
    if (spec.find(':') != std::string::npos) {
        std::vector<std::string> parts;
        std::stringstream in(spec);
        for (std::string part; std::getline(in, part, ':');) parts.push_back(part);
        if (parts.size() != 3 || spec.back() == ':')
            throw UsageError(what + ": expected FROM:TO:STEP");
        const double from = number(parts[0]), to = number(parts[1]), step = number(parts[2]);
        if (step == 0) throw UsageError(what + ": step 0");
        if ((to - from) * step < 0)
            throw UsageError(what + ": empty range (step " + parts[2] + " goes away from " +
                             parts[1] + ")");
        const double n = std::floor((to - from) / step + 1e-9) + 1;
        if (n > kMaxSweepValues)
            throw UsageError(what + ": " + fmt(n) + " values, at most " +
                             std::to_string(kMaxSweepValues));
        for (int i = 0; i < int(n); ++i) s.values.push_back(tidy(from + i * step));
    } else {
        std::stringstream in(spec);
        for (std::string part; std::getline(in, part, ',');) {
            if (part.empty()) throw UsageError(what + ": empty value in the list");
            s.values.push_back(number(part));
        }
        if (spec.back() == ',') throw UsageError(what + ": empty value in the list");
        if (int(s.values.size()) > kMaxSweepValues)
            throw UsageError(what + ": more than " + std::to_string(kMaxSweepValues) + " values");
    }
    return s;
}

std::optional<double> gaugeDiameterMm(double gauge) {
    for (const auto& [g, mm] : kGauges)
        if (std::abs(gauge - g) < 1e-9) return mm;
    return std::nullopt;
}

double gaugeForDiameter(double mm) {
    double best = kGauges.front().first;
    for (const auto& [g, d] : kGauges)
        if (std::abs(d - mm) < std::abs(*gaugeDiameterMm(best) - mm)) best = g;
    return best;
}

StudySetup makeStudySetup(Scene scene) {
    StudySetup s;
    const std::string where = scene.file.string();
    bool haveVitrector = false, haveLamp = false;
    for (std::size_t i = 0; i < scene.instruments.size(); ++i) {
        const InstrumentSpec& t = scene.instruments[i];
        if (!haveVitrector && t.kind == InstrumentKind::Vitrector)
            s.vitrector = i, haveVitrector = true;
        if (!haveLamp && t.lamp) s.lightPipe = i, haveLamp = true;
    }
    if (!haveVitrector)
        throw InputError(where +
                         ": /instruments: shadow-study needs a vitrector (type \"vitrector\")");
    if (!haveLamp)
        throw InputError(where + ": /instruments: shadow-study needs a light pipe with a lamp");
    s.retinaRadiusMm = retinaRadiusMm(scene.eye);
    s.pole = Eigen::Vector3d(0, 0, -s.retinaRadiusMm);
    s.normal = Eigen::Vector3d::UnitZ();
    const std::vector<PoseKey> poses = posesAt(scene, 0.0);
    const PoseKey& tip = poses[s.vitrector];
    const PoseKey& lamp = poses[s.lightPipe];
    const auto aim = rayExitSphere(lamp.tipMm, lamp.tipMm + lamp.direction, s.retinaRadiusMm);
    if (!aim)
        throw InputError(where + ": /instruments/" + std::to_string(s.lightPipe) +
                         ": the lamp must be inside the globe");
    s.lampAim = *aim;
    const Eigen::Vector3d aimNormal = -s.lampAim.normalized();
    const Eigen::Vector3d offset = lamp.tipMm - s.lampAim;
    Eigen::Vector3d side = offset - offset.dot(aimNormal) * aimNormal;
    if (side.norm() < 1e-9) side = -Eigen::Vector3d::UnitX() + aimNormal.x() * aimNormal;
    s.lampSide = side.normalized();
    s.extinctionPerMm = scene.vitreous.extinctionPerMm;
    const LampSpec& l = *scene.instruments[s.lightPipe].lamp;
    at(s.defaults, StudyParam::TipHeight) = tidy((tip.tipMm - s.pole).dot(s.normal));
    at(s.defaults, StudyParam::LampDistance) = tidy(offset.norm());
    at(s.defaults, StudyParam::LampAngle) =
        tidy(std::acos(std::clamp(offset.normalized().dot(aimNormal), -1.0, 1.0)) / kDeg);
    at(s.defaults, StudyParam::ConeAngle) = l.coneAngleDeg;
    at(s.defaults, StudyParam::SourceSize) = l.sourceSizeMm;
    at(s.defaults, StudyParam::Gauge) = gaugeForDiameter(scene.instruments[s.vitrector].gaugeMm);
    at(s.defaults, StudyParam::Density) = 1.0;
    s.scene = std::move(scene);
    return s;
}

std::vector<StudyConfig> expandSweeps(const StudySetup& setup, const std::vector<Sweep>& sweeps) {
    double total = 1;
    for (std::size_t i = 0; i < sweeps.size(); ++i) {
        for (std::size_t j = 0; j < i; ++j)
            if (sweeps[j].param == sweeps[i].param)
                throw UsageError("--sweep " + sweeps[i].text + ": " +
                                 studyParamInfo(sweeps[i].param).name + " is swept twice");
        total *= double(sweeps[i].values.size());
    }
    if (total > kMaxConfigs)
        throw UsageError("--sweep: " + fmt(total) + " configurations, at most " +
                         std::to_string(kMaxConfigs));
    std::vector<StudyConfig> out;
    for (int index = 0; index < int(total); ++index) {
        StudyConfig c{index, setup.defaults};
        int rest = index;
        for (const Sweep& s : sweeps) {
            const int n = int(s.values.size());
            at(c.values, s.param) = s.values[std::size_t(rest % n)];
            rest /= n;
        }
        out.push_back(c);
    }
    return out;
}

void applyConfig(const StudySetup& setup, const StudyConfig& config, Scene& scene) {
    scene = setup.scene;
    const StudyValues& v = config.values;
    InstrumentSpec& vit = scene.instruments[setup.vitrector];
    const std::vector<PoseKey> poses = posesAt(setup.scene, 0.0);
    PoseKey tip;
    tip.tipMm = setup.pole + at(v, StudyParam::TipHeight) * setup.normal;
    tip.direction = vit.portMm ? Eigen::Vector3d((tip.tipMm - *vit.portMm).normalized())
                               : poses[setup.vitrector].direction;
    vit.keys = {tip};
    if (const auto mm = gaugeDiameterMm(at(v, StudyParam::Gauge))) vit.gaugeMm = *mm;

    InstrumentSpec& pipe = scene.instruments[setup.lightPipe];
    const Eigen::Vector3d aimNormal = -setup.lampAim.normalized();
    const double angle = at(v, StudyParam::LampAngle) * kDeg;
    PoseKey lamp;
    lamp.tipMm =
        setup.lampAim + at(v, StudyParam::LampDistance) *
                            (std::cos(angle) * aimNormal + std::sin(angle) * setup.lampSide);
    lamp.direction = (setup.lampAim - lamp.tipMm).normalized();
    pipe.keys = {lamp};
    pipe.lamp->coneAngleDeg = at(v, StudyParam::ConeAngle);
    pipe.lamp->sourceSizeMm = at(v, StudyParam::SourceSize);
    scene.vitreous.extinctionPerMm = setup.extinctionPerMm * at(v, StudyParam::Density);
}

void validateConfig(const StudySetup& setup, const StudyConfig& config, int width, int height) {
    const StudyValues& v = config.values;
    const double R = setup.retinaRadiusMm;
    auto fail = [&](StudyParam p, const std::string& why) {
        throw UsageError(describe(config, setup) + ": " + studyParamInfo(p).name + " " +
                         fmt(at(v, p)) + " " + why);
    };
    const double h = at(v, StudyParam::TipHeight);
    if (h < 0) fail(StudyParam::TipHeight, "puts the tip into the retina (needs >= 0 mm)");
    if (h >= 2 * R)
        fail(StudyParam::TipHeight, "puts the tip outside the eye (needs < " + fmt(2 * R) + " mm)");
    const double angle = at(v, StudyParam::LampAngle);
    if (angle < 0 || angle >= 90) fail(StudyParam::LampAngle, "must be in [0, 90) degrees");
    if (at(v, StudyParam::LampDistance) <= 0) fail(StudyParam::LampDistance, "must be > 0 mm");
    const double cone = at(v, StudyParam::ConeAngle);
    if (cone < 1 || cone > 170) fail(StudyParam::ConeAngle, "must be in [1, 170] degrees");
    const double source = at(v, StudyParam::SourceSize);
    if (source < 0 || source > 5) fail(StudyParam::SourceSize, "must be in [0, 5] mm");
    if (!gaugeDiameterMm(at(v, StudyParam::Gauge)))
        fail(StudyParam::Gauge, "is not a needle gauge of the table (18-30)");
    if (at(v, StudyParam::Density) < 0) fail(StudyParam::Density, "must be >= 0");

    Scene scene;
    applyConfig(setup, config, scene);
    const PoseKey lamp = scene.instruments[setup.lightPipe].keys.front();
    if (lamp.tipMm.norm() >= R)
        fail(StudyParam::LampDistance, "with lamp_angle " + fmt(angle) +
                                           " puts the lamp outside the globe (" +
                                           fmt(lamp.tipMm.norm()) +
                                           " mm from the centre, the "
                                           "retina is at " +
                                           fmt(R) + " mm)");
    const Eigen::Vector3d apex = scene.instruments[setup.vitrector].keys.front().tipMm;
    if ((apex - lamp.tipMm).norm() < 0.5) fail(StudyParam::TipHeight, "puts the tip into the lamp");
    const auto shadow = rayExitSphere(lamp.tipMm, apex, R);
    const CameraKey cam = cameraAt(scene.camera, 0.0);
    const PixelProjector projector(
        render::Camera::lookAt(cam.positionMm.cast<float>(), cam.targetMm.cast<float>(),
                               cam.up.cast<float>(), float(cam.fovDeg)),
        width, height);
    auto inView = [&](const Eigen::Vector3d& p) {
        const auto px = projector.project(p);
        return px && px->x() >= 0.05 * width && px->x() <= 0.95 * width &&
               px->y() >= 0.05 * height && px->y() <= 0.95 * height;
    };
    if (!inView(apex)) fail(StudyParam::TipHeight, "puts the tip out of the camera's view");
    if (!shadow || !inView(*shadow) || (*shadow - apex).dot(apex - lamp.tipMm) < -1e-9)
        fail(StudyParam::TipHeight, "puts the tip's shadow out of the camera's view");
    const double offAxis =
        std::acos(std::clamp((*shadow - lamp.tipMm).normalized().dot(lamp.direction), -1.0, 1.0));
    if (offAxis > 0.5 * cone * kDeg * 0.9)
        fail(StudyParam::ConeAngle, "leaves the tip's shadow outside the lamp's cone");
}

// --- Image geometry -----------------------------------------------------------------------------

PixelProjector::PixelProjector(const render::Camera& camera, int width, int height)
    : mWidth(width), mHeight(height) {
    mClipFromWorld = camera.clipFromWorld(float(width) / float(height)).cast<double>();
    mWorldFromClip = mClipFromWorld.inverse();
}

std::optional<Eigen::Vector2d> PixelProjector::project(const Eigen::Vector3d& world) const {
    const Eigen::Vector4d c = mClipFromWorld * world.homogeneous();
    if (c.w() <= 0) return std::nullopt;
    const double x = c.x() / c.w(), y = c.y() / c.w();
    return Eigen::Vector2d((x + 1) * 0.5 * mWidth, (1 - y) * 0.5 * mHeight);
}

std::optional<Eigen::Vector3d> PixelProjector::retinaPoint(const Eigen::Vector2d& px,
                                                           double radiusMm) const {
    const double x = 2 * px.x() / mWidth - 1, y = 1 - 2 * px.y() / mHeight;
    const Eigen::Vector4d n = mWorldFromClip * Eigen::Vector4d(x, y, -1, 1);
    const Eigen::Vector4d f = mWorldFromClip * Eigen::Vector4d(x, y, 1, 1);
    const Eigen::Vector3d o = n.head<3>() / n.w();
    const Eigen::Vector3d d = (f.head<3>() / f.w() - o).normalized();
    const double b = o.dot(d), c = o.squaredNorm() - radiusMm * radiusMm;
    const double disc = b * b - c;
    if (disc < 0) return std::nullopt;
    return o + (-b + std::sqrt(disc)) * d;
}

double PixelProjector::retinaDistanceMm(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                                        double radiusMm) const {
    const auto p = retinaPoint(a, radiusMm), q = retinaPoint(b, radiusMm);
    if (!p || !q) return kNaN;
    return radiusMm * std::atan2(p->cross(*q).norm(), p->dot(*q));
}

double PixelProjector::mmPerPx(const Eigen::Vector2d& px, double radiusMm) const {
    const double dx =
        retinaDistanceMm(px - Eigen::Vector2d(0.5, 0), px + Eigen::Vector2d(0.5, 0), radiusMm);
    const double dy =
        retinaDistanceMm(px - Eigen::Vector2d(0, 0.5), px + Eigen::Vector2d(0, 0.5), radiusMm);
    return 0.5 * (dx + dy);
}

std::optional<Eigen::Vector3d> rayExitSphere(const Eigen::Vector3d& from,
                                             const Eigen::Vector3d& through, double radiusMm) {
    const Eigen::Vector3d dv = through - from;
    if (dv.norm() < 1e-12) return std::nullopt;
    const Eigen::Vector3d d = dv.normalized();
    const double b = from.dot(d), c = from.squaredNorm() - radiusMm * radiusMm;
    if (c >= 0) return std::nullopt;
    return from + (-b + std::sqrt(b * b - c)) * d;
}

// --- Prediction ---------------------------------------------------------------------------------

ShadowPredictor::ShadowPredictor(const StudySetup& setup, const Scene& scene,
                                 const render::Mesh& mesh, const PixelProjector& projector,
                                 int lampSamples)
    : mSetup(setup), mProjector(projector) {
    const std::vector<PoseKey> poses = posesAt(scene, 0.0);
    const InstrumentSpec& vit = scene.instruments[setup.vitrector];
    const PoseKey& tip = poses[setup.vitrector];
    const PoseKey& lamp = poses[setup.lightPipe];
    const double R = setup.retinaRadiusMm;
    mApex = tip.tipMm;
    mAxis = -tip.direction.normalized();
    mLamp = lamp.tipMm;
    mSourceMm = scene.instruments[setup.lightPipe].lamp->sourceSizeMm;

    // The tip region: the shaft up to where its shadow lies 3 mm from the apex's (enough for the
    // tip region and the penumbra's cross-section; beyond, rays from the lamp turn flat).
    const auto apexShadow = rayExitSphere(mLamp, mApex, R);
    double clipMm = 0.5;
    while (clipMm < 4.0) {
        const auto s = rayExitSphere(mLamp, mApex + clipMm * mAxis, R);
        if (!s || !apexShadow || (*s - *apexShadow).norm() > 3.0) break;
        clipMm += 0.1;
    }
    // Object z runs along the shaft, scaled by length / 30 (EyeModel.h).
    const Eigen::Affine3d worldFromObject = instrumentWorldFromObject(vit, tip).cast<double>();
    const double zClip = clipMm / (vit.lengthMm / 30.0);
    for (const Eigen::Vector3f& p : mesh.positions)
        if (p.z() <= zClip) mBody.push_back(worldFromObject * p.cast<double>());
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3)
        for (int e = 0; e < 3; ++e) {
            const Eigen::Vector3d a = mesh.positions[mesh.indices[t + e]].cast<double>();
            const Eigen::Vector3d b = mesh.positions[mesh.indices[t + (e + 1) % 3]].cast<double>();
            if ((a.z() - zClip) * (b.z() - zClip) >= 0) continue;
            const double s = (zClip - a.z()) / (b.z() - a.z());
            mBody.push_back(worldFromObject * (a + s * (b - a)));
        }

    std::vector<Eigen::Vector2d> silhouette;
    for (const Eigen::Vector3d& q : mBody)
        if (const auto px = projector.project(q)) silhouette.push_back(*px);
    mSilhouette = hullOf(silhouette);

    auto shadowHull = [&](const Eigen::Vector3d& from) {
        std::vector<Eigen::Vector2d> pts;
        for (const Eigen::Vector3d& q : mBody)
            if (const auto s = rayExitSphere(from, q, R))
                if (const auto px = projector.project(*s)) pts.push_back(*px);
        return hullOf(pts);
    };
    mHardShadow = shadowHull(mLamp);
    // Points of the lamp's disc (the fibre's end face, perpendicular to its axis), spread evenly
    // (Vogel's golden-angle disc).
    const Eigen::Vector3d u = anyPerpendicular(lamp.direction.normalized());
    const Eigen::Vector3d w = lamp.direction.normalized().cross(u);
    const int n = mSourceMm > 0 ? std::max(lampSamples, 1) : 1;
    for (int k = 0; k < n; ++k) {
        const double r = 0.5 * mSourceMm * std::sqrt((k + 0.5) / n);
        const double a = k * 2.399963229728653;
        mShadows.push_back(shadowHull(mLamp + r * (std::cos(a) * u + std::sin(a) * w)));
    }
}

double ShadowPredictor::visibility(const Eigen::Vector2d& px) const {
    int hidden = 0;
    for (const auto& hull : mShadows) hidden += inside(hull, px) ? 1 : 0;
    return 1.0 - double(hidden) / double(mShadows.size());
}

bool ShadowPredictor::inSilhouette(const Eigen::Vector2d& px) const {
    return inside(mSilhouette, px);
}

ShadowPrediction ShadowPredictor::predict() const {
    ShadowPrediction p;
    const double R = mSetup.retinaRadiusMm;
    const auto apexShadow = rayExitSphere(mLamp, mApex, R);
    p.apexPx = mProjector.project(mApex).value_or(Eigen::Vector2d(kNaN, kNaN));
    p.apexShadowPx = apexShadow
                         ? mProjector.project(*apexShadow).value_or(Eigen::Vector2d(kNaN, kNaN))
                         : Eigen::Vector2d(kNaN, kNaN);
    p.pointGapPx = (p.apexShadowPx - p.apexPx).norm();
    p.pointGapMm = mProjector.retinaDistanceMm(p.apexPx, p.apexShadowPx, R);
    p.mmPerPx = mProjector.mmPerPx(p.apexPx, R);
    p.hardGapPx = polygonDistance(mSilhouette, mHardShadow).distance;

    // The soft shadow's 50 % region on a 4x finer grid around the apex's shadow, outside the
    // silhouette; the gap is its closest approach to the silhouette.
    constexpr int kSub = 4;
    const double half = 2.5 / p.mmPerPx;
    const Eigen::Vector2d origin = p.apexShadowPx - Eigen::Vector2d(half, half);
    const int size = int(std::ceil(2 * half * kSub));
    cv::Mat count(size, size, CV_16U, cv::Scalar(0)), one(size, size, CV_8U);
    constexpr int kShift = 8;
    auto toGrid = [&](const std::vector<cv::Point2f>& hull) {
        std::vector<cv::Point> pts;
        // A grid cell (i, j) has its centre at origin + (i + 0.5) / kSub.
        for (const cv::Point2f& q : hull)
            pts.emplace_back(int(std::lround(((q.x - origin.x()) * kSub - 0.5) * (1 << kShift))),
                             int(std::lround(((q.y - origin.y()) * kSub - 0.5) * (1 << kShift))));
        return pts;
    };
    for (const auto& hull : mShadows) {
        if (hull.size() < 3) continue;
        one.setTo(0);
        cv::fillConvexPoly(one, toGrid(hull), cv::Scalar(1), cv::LINE_8, kShift);
        cv::add(count, one, count, cv::noArray(), CV_16U);
    }
    cv::Mat region = count > int(mShadows.size()) / 2;  // more than half the lamp hidden
    cv::Mat sil(size, size, CV_8U, cv::Scalar(0));
    if (mSilhouette.size() >= 3)
        cv::fillConvexPoly(sil, toGrid(mSilhouette), cv::Scalar(255), cv::LINE_8, kShift);
    region.setTo(0, sil);
    Pair best;
    for (int r = 0; r < size; ++r)
        for (int c = 0; c < size; ++c) {
            if (!region.at<uint8_t>(r, c)) continue;
            const bool interior = r > 0 && c > 0 && r + 1 < size && c + 1 < size &&
                                  region.at<uint8_t>(r - 1, c) && region.at<uint8_t>(r + 1, c) &&
                                  region.at<uint8_t>(r, c - 1) && region.at<uint8_t>(r, c + 1);
            if (interior) continue;
            const Eigen::Vector2d q = origin + Eigen::Vector2d(c + 0.5, r + 0.5) / kSub;
            const Eigen::Vector2d a = inside(mSilhouette, q) ? q : closestOnOutline(mSilhouette, q);
            if ((q - a).norm() < best.distance) best = {a, q, (q - a).norm()};
        }
    if (!std::isfinite(best.distance)) {
        p.gapPx = p.gapMm = kNaN;
        return p;
    }
    p.tipPx = best.a;
    p.shadowTipPx = best.b;
    // Region cells are centres inside the 50 % contour; the contour lies half a cell further.
    p.gapPx = std::max(0.0, best.distance - 0.5 / kSub);
    const double pairPx = (best.b - best.a).norm();
    p.gapMm = pairPx > 1e-6 ? p.gapPx * mProjector.retinaDistanceMm(best.a, best.b, R) / pairPx
                            : p.gapPx * p.mmPerPx;
    return p;
}

double ShadowPredictor::penumbraPx(const Eigen::Vector2d& centre, const Eigen::Vector2d& outward,
                                   double halfLengthPx) const {
    // Sampled as the measurement samples a render: at pixel centres, interpolated bilinearly.
    std::map<std::pair<int, int>, double> atPixel;
    auto pixel = [&](int c, int r) {
        const auto key = std::make_pair(c, r);
        auto it = atPixel.find(key);
        if (it == atPixel.end()) {
            const Eigen::Vector2d q = centreOf(c, r);
            it = atPixel.emplace(key, inSilhouette(q) ? kNaN : visibility(q)).first;
        }
        return it->second;
    };
    std::vector<double> t, v;
    for (double s = -halfLengthPx; s <= halfLengthPx; s += 0.1) {
        const Eigen::Vector2d q = centre + s * outward;
        const double x = q.x() - 0.5, y = q.y() - 0.5;
        const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
        const double fx = x - x0, fy = y - y0;
        t.push_back(s);
        v.push_back((1 - fy) * ((1 - fx) * pixel(x0, y0) + fx * pixel(x0 + 1, y0)) +
                    fy * ((1 - fx) * pixel(x0, y0 + 1) + fx * pixel(x0 + 1, y0 + 1)));
    }
    return outerEdge(t, v).width;
}

double ShadowPredictor::penumbraFormulaPx(const Eigen::Vector2d& edgePx) const {
    // The tip-region point whose (point-lamp) shadow lands nearest the edge casts it.
    const double R = mSetup.retinaRadiusMm;
    double best = std::numeric_limits<double>::infinity(), ratio = kNaN;
    for (const Eigen::Vector3d& q : mBody) {
        const auto s = rayExitSphere(mLamp, q, R);
        if (!s) continue;
        const auto px = mProjector.project(*s);
        if (!px || (*px - edgePx).norm() >= best) continue;
        best = (*px - edgePx).norm();
        // h / (H - h) by similar triangles along the ray: (lamp-receiver - lamp-blocker) /
        // lamp-blocker.
        ratio = ((*s - mLamp).norm() - (q - mLamp).norm()) / (q - mLamp).norm();
    }
    return mSourceMm * ratio / mProjector.mmPerPx(edgePx, R);
}

// --- Measurement --------------------------------------------------------------------------------

cv::Mat lampVisibility(const StudyImages& images, double minLampShare) {
    const cv::Mat ya = luminance(images.full), yb = luminance(images.noShadow);
    const cv::Mat yc = luminance(images.noInstruments), yd = luminance(images.noLamp);
    cv::Mat v(ya.size(), CV_32F);
    for (int r = 0; r < v.rows; ++r)
        for (int c = 0; c < v.cols; ++c) {
            const float lamp = yc.at<float>(r, c) - yd.at<float>(r, c);
            const bool ok = lamp > 1e-4f && lamp >= minLampShare * yc.at<float>(r, c);
            v.at<float>(r, c) = ok ? 1.0f - (yb.at<float>(r, c) - ya.at<float>(r, c)) / lamp
                                   : std::numeric_limits<float>::quiet_NaN();
        }
    return v;
}

ShadowMeasurement measureShadow(const StudyImages& images, const PixelProjector& projector,
                                double retinaRadiusMm, const Eigen::Vector2d& nearPx,
                                const MeasureSettings& settings) {
    ShadowMeasurement m;
    const cv::Mat& a = images.full;
    const int w = a.cols, h = a.rows;
    // Silhouette: where drawing the instruments changes the image.
    cv::Mat sil(h, w, CV_8U, cv::Scalar(0));
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            const cv::Vec4b p = images.noShadow.at<cv::Vec4b>(r, c);
            const cv::Vec4b q = images.noInstruments.at<cv::Vec4b>(r, c);
            int d = 0;
            for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(p[k]) - int(q[k])));
            if (d > settings.silhouetteThreshold) sil.at<uint8_t>(r, c) = 255;
        }
    // The vitrector's component: the one nearest the pixel we were given.
    cv::Mat labels;
    const int silLabel = nearestComponent(sil, nearPx, labels);
    if (silLabel == 0) {
        m.failure = "no instrument silhouette";
        return m;
    }
    const double mmPerPx = projector.mmPerPx(nearPx, retinaRadiusMm);
    const double tipRadius = settings.tipRegionMm / mmPerPx;
    const Blob silBlob = blobOf(labels, silLabel);
    m.silhouettePixels = int(silBlob.pixels.size());
    cv::Mat silMask = labels == silLabel;
    // The tip is the end of the silhouette away from the image border (the shaft enters there).
    auto borderDistance = [&](const Eigen::Vector2d& p) {
        return std::min({p.x(), w - p.x(), p.y(), h - p.y()});
    };
    Eigen::Vector2d tipEnd = extreme(silBlob.pixels, silBlob.axis);
    const Eigen::Vector2d otherEnd = extreme(silBlob.pixels, -silBlob.axis);
    if (borderDistance(otherEnd) > borderDistance(tipEnd)) tipEnd = otherEnd;

    // Shadow: where the lamp is less than half visible, outside every instrument's silhouette.
    const cv::Mat v = lampVisibility(images, settings.minLampShare);
    cv::Mat shadow(h, w, CV_8U, cv::Scalar(0));
    for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
            const float x = v.at<float>(r, c);
            if (!std::isnan(x) && x < settings.shadowVisibility && !sil.at<uint8_t>(r, c))
                shadow.at<uint8_t>(r, c) = 255;
        }
    cv::Mat shadowLabels;
    const int shLabel = nearestComponent(shadow, tipEnd, shadowLabels);
    if (shLabel == 0) {
        m.failure = "no shadow";
        return m;
    }
    const Blob shBlob = blobOf(shadowLabels, shLabel);
    m.shadowPixels = int(shBlob.pixels.size());
    cv::Mat shMask = shadowLabels == shLabel;
    // The shadow's tip: the end of its axis nearer the instrument's tip, refined on the axis of
    // the shadow's part near it (the shaft's shadow bends far from the tip).
    Eigen::Vector2d shTip = extreme(shBlob.pixels, shBlob.axis);
    {
        const Eigen::Vector2d other = extreme(shBlob.pixels, -shBlob.axis);
        if ((other - tipEnd).norm() < (shTip - tipEnd).norm()) shTip = other;
    }
    Eigen::Vector2d shAxis = localAxis(shBlob.pixels, shTip, 2.5 / mmPerPx, shBlob.axis);
    Eigen::Vector2d shCentroid(0, 0);
    int nNear = 0;
    for (const auto& p : shBlob.pixels)
        if ((p - shTip).norm() <= 2.5 / mmPerPx) shCentroid += p, ++nNear;
    shCentroid /= std::max(nNear, 1);
    if ((shCentroid - shTip).dot(shAxis) < 0) shAxis = -shAxis;  // into the shadow
    shTip = extreme(shBlob.pixels, shAxis);

    // The gap: the closest pair between silhouette and shadow near their tips. Pixel centres of
    // touching regions are 1 px apart, so the gap between their outlines is the distance - 1.
    const auto silEdge = boundaryNear(silMask, tipEnd, tipRadius);
    const auto shEdge = boundaryNear(shMask, shTip, tipRadius);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& p : silEdge)
        for (const auto& q : shEdge)
            if ((q - p).norm() < best) best = (q - p).norm(), m.tipPx = p, m.shadowTipPx = q;
    if (!std::isfinite(best)) {
        m.failure = "no silhouette or shadow near the tips";
        return m;
    }
    m.gapPx = std::max(0.0, best - 1.0);
    m.gapMm = m.gapPx * projector.retinaDistanceMm(m.tipPx, m.shadowTipPx, retinaRadiusMm) / best;

    // Penumbra: the profile of the lamp's visibility across the shadow a little behind its tip,
    // its outer edge (away from the instrument) from the profile's minimum to the lit level.
    cv::Mat vSeen = v.clone();
    vSeen.setTo(std::numeric_limits<float>::quiet_NaN(), sil);
    Eigen::Vector2d across(-shAxis.y(), shAxis.x());
    const Eigen::Vector2d c0 = shTip + settings.sectionBehindMm / mmPerPx * shAxis;
    if ((c0 - tipEnd).dot(across) < 0) across = -across;
    const double halfLength = 1.5 / mmPerPx;
    std::vector<double> t, prof;
    for (double s = -halfLength; s <= halfLength; s += 0.1) {
        t.push_back(s);
        prof.push_back(sample(vSeen, c0 + s * across));
    }
    const Edge e = outerEdge(t, prof);
    if (std::isnan(e.width)) {
        m.failure = "no shadow edge across the shadow";
        return m;
    }
    m.sectionCentre = c0 + e.tMin * across;
    m.sectionOutward = across;
    m.sectionHalfLengthPx = halfLength;
    m.edge10 = c0 + e.t10 * across;
    m.edge90 = c0 + e.t90 * across;
    m.penumbraPx = e.width;
    const cv::Mat ya = luminance(images.full), yb = luminance(images.noShadow);
    const double lit = sample(yb, m.sectionCentre), shaded = sample(ya, m.sectionCentre);
    m.contrast = lit > 0 ? (lit - shaded) / lit : kNaN;
    m.ok = true;
    return m;
}

// --- Rows ---------------------------------------------------------------------------------------

namespace {

nlohmann::json vec(const Eigen::Vector2d& v) {
    return {v.x(), v.y()};
}
Eigen::Vector2d vec(const nlohmann::json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>()};
}
// JSON has no NaN: null.
nlohmann::json num(double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
double num(const nlohmann::json& j) {
    return j.is_null() ? kNaN : j.get<double>();
}

}  // namespace

nlohmann::json toJson(const StudyRow& row) {
    nlohmann::json values;
    for (const StudyParamInfo& p : kParams) values[p.name] = at(row.config.values, p.param);
    const ShadowPrediction& p = row.predicted;
    const ShadowMeasurement& m = row.measured;
    return {{"config", row.config.index},
            {"key", row.key},
            {"values", values},
            {"predicted",
             {{"apex_px", vec(p.apexPx)},
              {"apex_shadow_px", vec(p.apexShadowPx)},
              {"point_gap_px", num(p.pointGapPx)},
              {"point_gap_mm", num(p.pointGapMm)},
              {"tip_px", vec(p.tipPx)},
              {"shadow_tip_px", vec(p.shadowTipPx)},
              {"gap_px", num(p.gapPx)},
              {"gap_mm", num(p.gapMm)},
              {"hard_gap_px", num(p.hardGapPx)},
              {"mm_per_px", num(p.mmPerPx)},
              {"penumbra_px", num(row.penumbraPxPredicted)},
              {"penumbra_formula_px", num(row.penumbraPxFormula)}}},
            {"measured",
             {{"ok", m.ok},
              {"failure", m.failure},
              {"tip_px", vec(m.tipPx)},
              {"shadow_tip_px", vec(m.shadowTipPx)},
              {"gap_px", num(m.gapPx)},
              {"gap_mm", num(m.gapMm)},
              {"section_centre_px", vec(m.sectionCentre)},
              {"section_outward", vec(m.sectionOutward)},
              {"section_half_length_px", num(m.sectionHalfLengthPx)},
              {"edge10_px", vec(m.edge10)},
              {"edge90_px", vec(m.edge90)},
              {"penumbra_px", num(m.penumbraPx)},
              {"contrast", num(m.contrast)},
              {"silhouette_pixels", m.silhouettePixels},
              {"shadow_pixels", m.shadowPixels}}},
            {"mm_per_px", num(row.mmPerPx)}};
}

StudyRow rowFromJson(const nlohmann::json& j) {
    StudyRow row;
    row.config.index = j.at("config").get<int>();
    row.key = j.at("key").get<std::string>();
    for (const StudyParamInfo& p : kParams)
        at(row.config.values, p.param) = j.at("values").at(p.name).get<double>();
    const nlohmann::json& p = j.at("predicted");
    row.predicted.apexPx = vec(p.at("apex_px"));
    row.predicted.apexShadowPx = vec(p.at("apex_shadow_px"));
    row.predicted.pointGapPx = num(p.at("point_gap_px"));
    row.predicted.pointGapMm = num(p.at("point_gap_mm"));
    row.predicted.tipPx = vec(p.at("tip_px"));
    row.predicted.shadowTipPx = vec(p.at("shadow_tip_px"));
    row.predicted.gapPx = num(p.at("gap_px"));
    row.predicted.gapMm = num(p.at("gap_mm"));
    row.predicted.hardGapPx = num(p.at("hard_gap_px"));
    row.predicted.mmPerPx = num(p.at("mm_per_px"));
    row.penumbraPxPredicted = num(p.at("penumbra_px"));
    row.penumbraPxFormula = num(p.at("penumbra_formula_px"));
    const nlohmann::json& m = j.at("measured");
    row.measured.ok = m.at("ok").get<bool>();
    row.measured.failure = m.at("failure").get<std::string>();
    row.measured.tipPx = vec(m.at("tip_px"));
    row.measured.shadowTipPx = vec(m.at("shadow_tip_px"));
    row.measured.gapPx = num(m.at("gap_px"));
    row.measured.gapMm = num(m.at("gap_mm"));
    row.measured.sectionCentre = vec(m.at("section_centre_px"));
    row.measured.sectionOutward = vec(m.at("section_outward"));
    row.measured.sectionHalfLengthPx = num(m.at("section_half_length_px"));
    row.measured.edge10 = vec(m.at("edge10_px"));
    row.measured.edge90 = vec(m.at("edge90_px"));
    row.measured.penumbraPx = num(m.at("penumbra_px"));
    row.measured.contrast = num(m.at("contrast"));
    row.measured.silhouettePixels = m.at("silhouette_pixels").get<int>();
    row.measured.shadowPixels = m.at("shadow_pixels").get<int>();
    row.mmPerPx = num(j.at("mm_per_px"));
    return row;
}

std::string csvHeader() {
    std::string h = "config";
    for (const StudyParamInfo& p : kParams) h += std::string(",") + p.name;
    h += ",gap_px_measured,gap_px_predicted,gap_mm_measured,gap_mm_predicted,"
         "penumbra_px_measured,penumbra_px_predicted,contrast,"
         "gap_px_point,gap_mm_point,gap_px_hard,penumbra_px_formula,"
         "penumbra_mm_measured,penumbra_mm_predicted,mm_per_px,"
         "tip_x_px,tip_y_px,shadow_tip_x_px,shadow_tip_y_px,measured";
    return h;
}

std::string csvLine(const StudyRow& row) {
    auto f = [](double v, int digits) -> std::string {
        if (!std::isfinite(v)) return "";
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.*f", digits, v);
        // No "-0.000": the same value must print the same.
        if (std::string(buf).find_first_not_of("-0.") == std::string::npos) {
            std::snprintf(buf, sizeof buf, "%.*f", digits, 0.0);
        }
        return buf;
    };
    const ShadowPrediction& p = row.predicted;
    const ShadowMeasurement& m = row.measured;
    const double nan = kNaN;
    std::string line = std::to_string(row.config.index);
    for (const StudyParamInfo& q : kParams) line += "," + fmt(at(row.config.values, q.param));
    const std::vector<std::pair<double, int>> cols{{m.ok ? m.gapPx : nan, 3},
                                                   {p.gapPx, 3},
                                                   {m.ok ? m.gapMm : nan, 4},
                                                   {p.gapMm, 4},
                                                   {m.ok ? m.penumbraPx : nan, 3},
                                                   {row.penumbraPxPredicted, 3},
                                                   {m.ok ? m.contrast : nan, 4},
                                                   {p.pointGapPx, 3},
                                                   {p.pointGapMm, 4},
                                                   {p.hardGapPx, 3},
                                                   {row.penumbraPxFormula, 3},
                                                   {m.ok ? m.penumbraPx * row.mmPerPx : nan, 4},
                                                   {row.penumbraPxPredicted * row.mmPerPx, 4},
                                                   {row.mmPerPx, 5},
                                                   {m.ok ? m.tipPx.x() : nan, 2},
                                                   {m.ok ? m.tipPx.y() : nan, 2},
                                                   {m.ok ? m.shadowTipPx.x() : nan, 2},
                                                   {m.ok ? m.shadowTipPx.y() : nan, 2}};
    for (const auto& [v, d] : cols) line += "," + f(v, d);
    line += m.ok ? ",1" : ",0";
    return line;
}

}  // namespace vitreo
