#include "tools/studies/ImageWarp.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.h"
#include "core/Material.h"

namespace vitreo {

namespace {

using Point = std::array<float, 2>;

// Barycentric slack: a pixel centre on a shared edge gives each of the two triangles a weight
// of 0 up to rounding (~1e-10 in double for coordinates up to 10^4), so both accept it and no
// crack opens between them; the slack is far below one pixel.
constexpr double kEdgeSlack = 1e-7;
// Twice the area (pixels^2) under which a triangle is skipped as degenerate.
constexpr double kMinArea2 = 1e-9;

struct Sampler {
    const cv::Mat& image;

    // Bilinear lookup with clamp-to-edge; pixel centres at integer coordinates.
    uint8_t operator()(double u, double v) const {
        const int w = image.cols, h = image.rows;
        u = std::clamp(u, 0.0, double(w - 1));
        v = std::clamp(v, 0.0, double(h - 1));
        const int x0 = std::min(int(u), w - 1), y0 = std::min(int(v), h - 1);
        const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
        const double fx = u - x0, fy = v - y0;
        const uint8_t* r0 = image.ptr<uint8_t>(y0);
        const uint8_t* r1 = image.ptr<uint8_t>(y1);
        const double top = r0[x0] + fx * (r0[x1] - r0[x0]);
        const double bottom = r1[x0] + fx * (r1[x1] - r1[x0]);
        return static_cast<uint8_t>(std::lround(std::clamp(top + fy * (bottom - top), 0.0, 255.0)));
    }
};

// E(a, b, p): twice the signed area of (a, b, p).
inline double edge(const Point& a, const Point& b, double px, double py) {
    return (double(b[0]) - a[0]) * (py - a[1]) - (double(b[1]) - a[1]) * (px - a[0]);
}

// Fills the output pixels whose centres lie in triangle (p0, p1, p2) (either orientation) with
// the source sampled at the affinely interpolated texture point.
bool drawTriangle(const Point& p0, const Point& p1, const Point& p2, const Point& t0,
                  const Point& t1, const Point& t2, const Sampler& sample, cv::Mat& out,
                  cv::Mat* coverage) {
    const double area2 = edge(p0, p1, p2[0], p2[1]);
    if (!(std::fabs(area2) > kMinArea2)) return false;  // also rejects NaN
    const double inv = 1.0 / area2;
    const auto lo = [](float a, float b, float c) { return std::min({a, b, c}); };
    const auto hi = [](float a, float b, float c) { return std::max({a, b, c}); };
    const int x0 = std::max(0, int(std::ceil(lo(p0[0], p1[0], p2[0]) - 1e-4)));
    const int x1 = std::min(out.cols - 1, int(std::floor(hi(p0[0], p1[0], p2[0]) + 1e-4)));
    const int y0 = std::max(0, int(std::ceil(lo(p0[1], p1[1], p2[1]) - 1e-4)));
    const int y1 = std::min(out.rows - 1, int(std::floor(hi(p0[1], p1[1], p2[1]) + 1e-4)));
    for (int y = y0; y <= y1; ++y) {
        uint8_t* row = out.ptr<uint8_t>(y);
        uint8_t* cov = coverage ? coverage->ptr<uint8_t>(y) : nullptr;
        for (int x = x0; x <= x1; ++x) {
            const double l0 = edge(p1, p2, x, y) * inv;
            const double l1 = edge(p2, p0, x, y) * inv;
            const double l2 = edge(p0, p1, x, y) * inv;
            if (l0 < -kEdgeSlack || l1 < -kEdgeSlack || l2 < -kEdgeSlack) continue;
            const double u = l0 * t0[0] + l1 * t1[0] + l2 * t2[0];
            const double v = l0 * t0[1] + l1 * t1[1] + l2 * t2[1];
            row[x] = sample(u, v);
            if (cov) cov[x] = 255;
        }
    }
    return true;
}

}  // namespace

WarpStats warpImage(const cv::Mat& source, const WarpMesh& mesh, cv::Mat& out, cv::Mat* coverage) {
    if (source.type() != CV_8UC1 || source.empty() || out.type() != CV_8UC1)
        throw ValueError("warpImage: source and output must be non-empty 8-bit gray");
    const size_t vertices = static_cast<size_t>(mesh.cols) * static_cast<size_t>(mesh.rows);
    if (mesh.cols < 0 || mesh.rows < 0 || mesh.src.size() != vertices ||
        mesh.dst.size() != vertices)
        throw ValueError("warpImage: mesh arrays do not match its " + std::to_string(mesh.cols) +
                         " x " + std::to_string(mesh.rows) + " vertices");
    if (coverage) *coverage = cv::Mat::zeros(out.size(), CV_8UC1);
    const Sampler sample{source};
    WarpStats stats;
    for (int b = 0; b + 1 < mesh.rows; ++b) {
        for (int a = 0; a + 1 < mesh.cols; ++a) {
            const size_t v00 = static_cast<size_t>(b) * mesh.cols + a, v10 = v00 + 1;
            const size_t v01 = v00 + mesh.cols, v11 = v01 + 1;
            const auto& d = mesh.dst;
            const auto& s = mesh.src;
            for (const auto& [i, j, k] :
                 {std::array<size_t, 3>{v00, v10, v11}, std::array<size_t, 3>{v00, v11, v01}}) {
                if (drawTriangle(d[i], d[j], d[k], s[i], s[j], s[k], sample, out, coverage))
                    ++stats.triangles;
                else
                    ++stats.degenerate;
            }
        }
    }
    if (coverage) stats.covered = static_cast<size_t>(cv::countNonZero(*coverage));
    return stats;
}

ImageLatticeMap::ImageLatticeMap(const core::Lattice& lattice, int imageWidth, int imageHeight,
                                 int cell)
    : width_(imageWidth), height_(imageHeight), cell_(cell) {
    if (imageWidth <= 0 || imageHeight <= 0 || cell <= 0)
        throw ValueError("ImageLatticeMap: bad image size or cell");
    cols_ = (imageWidth + cell - 1) / cell;
    rows_ = (imageHeight + cell - 1) / cell;
    elements_.resize(static_cast<size_t>(cols_) * rows_);
    for (int j = 0; j < rows_; ++j) {
        for (int i = 0; i < cols_; ++i) {
            const int32_t e = lattice.find({i, j, 0});
            if (e < 0)
                throw ValueError("ImageLatticeMap: the lattice has no element (" +
                                 std::to_string(i) + ", " + std::to_string(j) + ")");
            elements_[static_cast<size_t>(j) * cols_ + i] = static_cast<uint32_t>(e);
        }
    }
    if (lattice.size() != elements_.size())
        throw ValueError("ImageLatticeMap: the lattice has " + std::to_string(lattice.size()) +
                         " elements, the image " + std::to_string(elements_.size()));
    cellOf_.resize(elements_.size());
    for (size_t c = 0; c < elements_.size(); ++c) cellOf_[elements_[c]] = uint32_t(c);
    // A block's centre; the last block of a row or column may be partial.
    const auto centre = [cell](int i, int extent) {
        return 0.5f * float(cell * i + std::min(cell * i + cell, extent) - 1);
    };
    for (int i = 0; i < cols_; ++i) centreX_.push_back(centre(i, imageWidth));
    for (int j = 0; j < rows_; ++j) centreY_.push_back(centre(j, imageHeight));
}

std::array<float, 2> ImageLatticeMap::imagePosition(const core::Lattice& lattice,
                                                    uint32_t e) const {
    const int i = int(cellOf_[e] % uint32_t(cols_)), j = int(cellOf_[e] / uint32_t(cols_));
    const core::Vec3f p = lattice.position(e);
    return {centreX_[i] + float(cell_) * (p[0] - float(i)),
            centreY_[j] + float(cell_) * (p[1] - float(j))};
}

WarpMesh ImageLatticeMap::mesh(const core::Lattice& lattice, std::array<float, 2> offset) const {
    WarpMesh m;
    m.cols = cols_ + 2;
    m.rows = rows_ + 2;
    m.src.resize(static_cast<size_t>(m.cols) * m.rows);
    m.dst.resize(m.src.size());
    const float* px = lattice.positions(0);
    const float* py = lattice.positions(1);
    for (int b = 0; b < m.rows; ++b) {
        const int j = std::clamp(b - 1, 0, rows_ - 1);
        const float sy = b == 0 ? -0.5f : b == m.rows - 1 ? float(height_) - 0.5f : centreY_[j];
        for (int a = 0; a < m.cols; ++a) {
            const int i = std::clamp(a - 1, 0, cols_ - 1);
            const float sx = a == 0 ? -0.5f : a == m.cols - 1 ? float(width_) - 0.5f : centreX_[i];
            const uint32_t e = element(i, j);
            const size_t v = static_cast<size_t>(b) * m.cols + a;
            m.src[v] = {sx, sy};
            // Border vertices follow their nearest element rigidly.
            m.dst[v] = {sx + float(cell_) * (px[e] - float(i)) + offset[0],
                        sy + float(cell_) * (py[e] - float(j)) + offset[1]};
        }
    }
    return m;
}

std::vector<std::pair<uint32_t, uint32_t>> violatedLinks(const core::Lattice& lattice,
                                                         float tolerance) {
    std::array<std::vector<core::HalfLimits>, 3> lim;
    for (int c = 0; c < 3; ++c) lim[c] = core::halfLimitsForAxis(lattice.materials(), c);
    const uint16_t* mat = lattice.materialIndices();
    std::vector<std::pair<uint32_t, uint32_t>> out;
    for (size_t e = 0; e < lattice.size(); ++e) {
        for (int d : {int(core::kPosX), int(core::kPosY), int(core::kPosZ)}) {
            const int32_t n = lattice.neighbour(e, d);
            if (n < 0) continue;
            bool bad = false;
            for (int c = 0; c < 3 && !bad; ++c) {
                const core::HalfLimits a = lim[c][mat[e]], b = lim[c][mat[n]];
                const float xn = lattice.positions(c)[n], xe = lattice.positions(c)[e];
                // Same interval and rounding as core::checkLinks: e's interval given n.
                float lo, hi;
                if (core::axisOf(d) == c) {
                    lo = xn - (a.hi + b.hi);
                    hi = xn - (a.lo + b.lo);
                } else {
                    lo = xn - (a.shear + b.shear);
                    hi = xn + (a.shear + b.shear);
                }
                bad = std::max(lo - xe, xe - hi) > tolerance;
            }
            if (bad) out.emplace_back(static_cast<uint32_t>(e), static_cast<uint32_t>(n));
        }
    }
    return out;
}

}  // namespace vitreo
