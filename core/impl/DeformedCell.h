// The deformed cells of a lattice, for the density export (core/DensityExport.cpp): each
// element's voxel cube with its corners displaced, its trilinear map and the map's inversion,
// the corners' displacements (from a grid or a dense box), and the mask of cells that may have
// moved. Internal: included by that one unit (functions with internal linkage).
#pragma once

#include <openvdb/openvdb.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/Lattice.h"

namespace vitreo::core::impl {
namespace {

using openvdb::Coord;

/// Trilinear map of a hexahedral cell, corners indexed sx + 2 sy + 4 sz, in monomial form
/// X(u, v, w) = a + b u + c v + d w + e uv + f uw + g vw + h uvw (the same map as the corners'
/// weighted sum, at a third of its cost per evaluation).
struct Cell {
    std::array<std::array<double, 3>, 8> p;
    std::array<std::array<double, 3>, 8> m;  // a, b, c, d, e, f, g, h

    void prepare() {
        for (int k = 0; k < 3; ++k) {
            const double p0 = p[0][k], p1 = p[1][k], p2 = p[2][k], p3 = p[3][k];
            const double p4 = p[4][k], p5 = p[5][k], p6 = p[6][k], p7 = p[7][k];
            m[0][k] = p0;
            m[1][k] = p1 - p0;
            m[2][k] = p2 - p0;
            m[3][k] = p4 - p0;
            m[4][k] = p3 - p2 - p1 + p0;
            m[5][k] = p5 - p4 - p1 + p0;
            m[6][k] = p6 - p4 - p2 + p0;
            m[7][k] = p7 - p6 - p5 - p3 + p4 + p2 + p1 - p0;
        }
    }

    void eval(const double u[3], double x[3], double jac[3][3]) const {
        const double uv = u[0] * u[1], uw = u[0] * u[2], vw = u[1] * u[2];
        for (int k = 0; k < 3; ++k) {
            x[k] = m[0][k] + m[1][k] * u[0] + m[2][k] * u[1] + m[3][k] * u[2] + m[4][k] * uv +
                   m[5][k] * uw + m[6][k] * vw + m[7][k] * uv * u[2];
            jac[k][0] = m[1][k] + m[4][k] * u[1] + m[5][k] * u[2] + m[7][k] * vw;
            jac[k][1] = m[2][k] + m[4][k] * u[0] + m[6][k] * u[2] + m[7][k] * uw;
            jac[k][2] = m[3][k] + m[5][k] * u[0] + m[6][k] * u[1] + m[7][k] * uv;
        }
    }
};

double det3(const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/// A test that proves points outside a cell without Newton's iterations. About the cell's
/// centre c = (1/2, 1/2, 1/2), X(u) = X(c) + J(c) (u - c) + R(u), and with s = u - c in
/// [-1/2, 1/2]^3 the remainder is e s_u s_v + f s_u s_w + g s_v s_w + h (s_u s_v s_w + (s_u s_v +
/// s_u s_w + s_v s_w) / 2), so |R_k| <= (|e_k| + |f_k| + |g_k|) / 4 + |h_k| / 2. A point q = X(u*)
/// of the cell then has |u* - u0| <= |J(c)^-1| |R| per component, u0 = c + J(c)^-1 (q - X(c)):
/// where u0 lies further outside [0, 1] than that, q is not in the cell.
struct CellOutsideTest {
    bool usable = false;
    double centre[3], inverse[3][3], bound[3];

    explicit CellOutsideTest(const Cell& cell) {
        const double c[3] = {0.5, 0.5, 0.5};
        double j[3][3];
        cell.eval(c, centre, j);
        const double det = det3(j);
        if (!(std::fabs(det) > 1e-9)) return;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) {
                // inverse = adj(J) / det; adj's (r, k) entry is J's (k, r) cofactor.
                const int k1 = (k + 1) % 3, k2 = (k + 2) % 3, r1 = (r + 1) % 3, r2 = (r + 2) % 3;
                inverse[r][k] = (j[k1][r1] * j[k2][r2] - j[k1][r2] * j[k2][r1]) / det;
            }
        double rem[3];
        for (int k = 0; k < 3; ++k)
            rem[k] = (std::fabs(cell.m[4][k]) + std::fabs(cell.m[5][k]) + std::fabs(cell.m[6][k])) /
                         4.0 +
                     std::fabs(cell.m[7][k]) / 2.0;
        for (int r = 0; r < 3; ++r)
            bound[r] = std::fabs(inverse[r][0]) * rem[0] + std::fabs(inverse[r][1]) * rem[1] +
                       std::fabs(inverse[r][2]) * rem[2];
        usable = true;
    }

    /// True only where q is certainly outside the cell by more than `margin` in u.
    bool outside(const double q[3], double margin) const {
        if (!usable) return false;
        const double d[3] = {q[0] - centre[0], q[1] - centre[1], q[2] - centre[2]};
        for (int r = 0; r < 3; ++r) {
            const double u0 =
                0.5 + inverse[r][0] * d[0] + inverse[r][1] * d[1] + inverse[r][2] * d[2];
            const double slack = bound[r] + margin;
            if (u0 < -slack || u0 > 1.0 + slack) return true;
        }
        return false;
    }
};

/// Newton's method for X(u) = q; returns false if it does not converge. It starts where the
/// cell's first corner and edges put q (exact for a translated unit cube, close for the nearly
/// rigid cells of gel), clamped to the cell.
bool invert(const Cell& cell, const double q[3], double u[3], double& jacobian) {
    for (int k = 0; k < 3; ++k) {
        const double edge = cell.m[1 + k][k];
        u[k] = std::clamp(std::fabs(edge) > 1e-6 ? (q[k] - cell.m[0][k]) / edge : 0.5, 0.0, 1.0);
    }
    for (int it = 0; it < 12; ++it) {
        double x[3], j[3][3];
        cell.eval(u, x, j);
        const double r[3] = {q[0] - x[0], q[1] - x[1], q[2] - x[2]};
        const double det = det3(j);
        jacobian = det;
        if (std::fabs(det) < 1e-12) return false;
        if (std::fabs(r[0]) + std::fabs(r[1]) + std::fabs(r[2]) < 1e-9) return true;
        // J du = r through the adjugate (the cofactors are shared by the three unknowns).
        const double c00 = j[1][1] * j[2][2] - j[1][2] * j[2][1];
        const double c01 = j[0][2] * j[2][1] - j[0][1] * j[2][2];
        const double c02 = j[0][1] * j[1][2] - j[0][2] * j[1][1];
        const double c10 = j[1][2] * j[2][0] - j[1][0] * j[2][2];
        const double c11 = j[0][0] * j[2][2] - j[0][2] * j[2][0];
        const double c12 = j[0][2] * j[1][0] - j[0][0] * j[1][2];
        const double c20 = j[1][0] * j[2][1] - j[1][1] * j[2][0];
        const double c21 = j[0][1] * j[2][0] - j[0][0] * j[2][1];
        const double c22 = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        const double du[3] = {(c00 * r[0] + c01 * r[1] + c02 * r[2]) / det,
                              (c10 * r[0] + c11 * r[1] + c12 * r[2]) / det,
                              (c20 * r[0] + c21 * r[1] + c22 * r[2]) / det};
        double step = 0, outside = 0;
        for (int k = 0; k < 3; ++k) {
            u[k] += du[k];
            step = std::max(step, std::fabs(du[k]));
            outside = std::max({outside, -u[k], u[k] - 1.0});
        }
        if (std::fabs(u[0]) > 4 || std::fabs(u[1]) > 4 || std::fabs(u[2]) > 4) return false;
        // Converging (Newton's steps shrink quadratically) and further outside the cell than
        // the steps left can bring it back: q is not in this cell.
        if (step < 0.1 && outside > 2 * step + 1e-3) return false;
    }
    double x[3], j[3][3];
    cell.eval(u, x, j);
    jacobian = det3(j);
    return std::fabs(q[0] - x[0]) + std::fabs(q[1] - x[1]) + std::fabs(q[2] - x[2]) < 1e-6;
}

/// Index-space displacements of the present elements on their rest voxels.
openvdb::Vec3fGrid::Ptr indexDisplacement(const Lattice& lattice) {
    auto grid = openvdb::Vec3fGrid::create(openvdb::Vec3f(0.0f));
    auto acc = grid->getAccessor();
    lattice.forEachElement([&](size_t e, const Coord3& r) {
        if (lattice.removed(e)) return;
        const Vec3f p = lattice.position(e);
        acc.setValue(Coord(r[0], r[1], r[2]),
                     openvdb::Vec3f(p[0] - float(r[0]), p[1] - float(r[1]), p[2] - float(r[2])));
    });
    return grid;
}

/// Displacement of the cell corner whose 2x2x2 surrounding voxels start at `lower`. A pure
/// function of the corner (never of the cell asking), so all cells sharing a corner agree
/// and the deformed cells tile without cracks. Inside the body it is the mean displacement of
/// the 8 elements around the corner; where some are missing (the boundary) each present
/// element extrapolates its displacement to the corner with its own displacement gradient
/// (central or one-sided differences), so boundary cells deform like their neighbours
/// instead of being half as stretched, which would bias the mass at the boundary.
template <class Lookup>
class CornerField {
public:
    explicit CornerField(Lookup lookup) : acc_(std::move(lookup)) {}

    openvdb::Vec3d displacement(const Coord& lower) {
        openvdb::Vec3f d[8];
        // Inside a dense box with all 8 present (most corners): the same mean, read directly.
        if constexpr (requires { acc_.allEight(lower, d); }) {
            if (acc_.allEight(lower, d)) {
                openvdb::Vec3d sum(0.0);
                for (int s = 0; s < 8; ++s) sum += openvdb::Vec3d(d[s]);
                return sum / 8.0;
            }
        }
        bool present[8];
        int n = 0;
        for (int s = 0; s < 8; ++s) {
            present[s] = acc_.probeValue(lower.offsetBy(s & 1, (s >> 1) & 1, (s >> 2) & 1), d[s]);
            n += present[s];
        }
        openvdb::Vec3d sum(0.0);
        if (n == 8) {
            for (int s = 0; s < 8; ++s) sum += openvdb::Vec3d(d[s]);
            return sum / 8.0;
        }
        for (int s = 0; s < 8; ++s) {
            if (!present[s]) continue;
            const Coord p = lower.offsetBy(s & 1, (s >> 1) & 1, (s >> 2) & 1);
            const double toCorner[3] = {(s & 1) ? -0.5 : 0.5, ((s >> 1) & 1) ? -0.5 : 0.5,
                                        ((s >> 2) & 1) ? -0.5 : 0.5};
            openvdb::Vec3d v(d[s]);
            for (int a = 0; a < 3; ++a) {
                Coord step(0, 0, 0);
                step[a] = 1;
                openvdb::Vec3f plus(0.0f), minus(0.0f);
                const bool hasPlus = acc_.probeValue(p + step, plus);
                const bool hasMinus = acc_.probeValue(p - step, minus);
                openvdb::Vec3d grad(0.0);
                if (hasPlus && hasMinus) {
                    grad = (openvdb::Vec3d(plus) - openvdb::Vec3d(minus)) * 0.5;
                } else if (hasPlus) {
                    grad = openvdb::Vec3d(plus) - openvdb::Vec3d(d[s]);
                } else if (hasMinus) {
                    grad = openvdb::Vec3d(d[s]) - openvdb::Vec3d(minus);
                }
                v += grad * toCorner[a];
            }
            sum += v;
        }
        return sum / static_cast<double>(n);
    }

private:
    Lookup acc_;
};

/// The present elements' index-space displacements on a dense box over the lattice's blocks,
/// for lattices that fill most of their bounding box (the procedural eye: about half): the
/// same values as indexDisplacement's grid, looked up without a tree walk.
struct DenseField {
    Coord lo;
    int ny = 0, nz = 0;
    Coord hi;
    std::vector<openvdb::Vec3f> disp;
    std::vector<uint8_t> present;
    std::vector<uint8_t> displaced;  ///< present with a non-zero displacement

    size_t index(const Coord& c) const {
        return (size_t(c.x() - lo.x()) * size_t(ny) + size_t(c.y() - lo.y())) * size_t(nz) +
               size_t(c.z() - lo.z());
    }
    bool inside(const Coord& c) const {
        return c.x() >= lo.x() && c.y() >= lo.y() && c.z() >= lo.z() && c.x() <= hi.x() &&
               c.y() <= hi.y() && c.z() <= hi.z();
    }
};

/// A DenseField read the way CornerField reads a grid accessor.
struct DenseLookup {
    const DenseField* field;
    /// The 8 voxels lower + (0|1, 0|1, 0|1), in CornerField's order, when all are present.
    bool allEight(const Coord& lower, openvdb::Vec3f d[8]) const {
        const Coord upper = lower.offsetBy(1);
        if (!field->inside(lower) || !field->inside(upper)) return false;
        const size_t base = field->index(lower);
        const size_t sx = size_t(field->ny) * size_t(field->nz), sy = size_t(field->nz);
        for (int s = 0; s < 8; ++s) {
            const size_t i = base + ((s & 1) ? sx : 0) + (((s >> 1) & 1) ? sy : 0) + ((s >> 2) & 1);
            if (!field->present[i]) return false;
            d[s] = field->disp[i];
        }
        return true;
    }
    bool probeValue(const Coord& c, openvdb::Vec3f& v) const {
        if (!field->inside(c)) return false;
        const size_t i = field->index(c);
        if (!field->present[i]) return false;
        v = field->disp[i];
        return true;
    }
};

/// The dense path is taken when the box holds at most this many voxels per element: its arrays
/// (about 22 bytes a voxel) then stay within the lattice's own footprint (about 200 bytes an
/// element, README's memory budget).
constexpr size_t kDenseVoxelsPerElement = 4;

/// Writes element e (at rest voxel r) into the field.
inline void setDenseElement(const Lattice& lattice, DenseField& f, size_t e, const Coord3& r) {
    const size_t i = f.index(Coord(r[0], r[1], r[2]));
    if (lattice.removed(e)) {
        f.present[i] = 0;
        f.displaced[i] = 0;
        f.disp[i] = openvdb::Vec3f(0.0f);
        return;
    }
    const Vec3f p = lattice.position(e);
    f.present[i] = 1;
    f.disp[i] = openvdb::Vec3f(p[0] - float(r[0]), p[1] - float(r[1]), p[2] - float(r[2]));
    f.displaced[i] = f.disp[i] != openvdb::Vec3f(0.0f);
}

/// Fills `f` (reusing its arrays) with the lattice's block box; false when the lattice is too
/// sparse for a dense field.
bool denseField(const Lattice& lattice, DenseField& f) {
    const std::vector<VoxelBlock>& blocks = lattice.blocks();
    if (blocks.empty()) return false;
    Coord lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
    for (const VoxelBlock& b : blocks) {
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], b.origin[c]);
            hi[c] = std::max(hi[c], b.origin[c] + 7);
        }
    }
    const size_t volume =
        size_t(hi.x() - lo.x() + 1) * size_t(hi.y() - lo.y() + 1) * size_t(hi.z() - lo.z() + 1);
    if (volume > kDenseVoxelsPerElement * std::max<size_t>(lattice.activeCount(), 1)) return false;
    f.lo = lo;
    f.hi = hi;
    f.ny = hi.y() - lo.y() + 1;
    f.nz = hi.z() - lo.z() + 1;
    f.disp.assign(volume, openvdb::Vec3f(0.0f));
    f.present.assign(volume, 0);
    f.displaced.assign(volume, 0);
    // Each element writes its own voxel: the blocks in parallel.
    tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 16),
                      [&](const tbb::blocked_range<size_t>& range) {
                          for (size_t b = range.begin(); b < range.end(); ++b)
                              lattice.forEachInBlock(b, [&](size_t e, const Coord3& r) {
                                  setDenseElement(lattice, f, e, r);
                              });
                      });
    return true;
}

/// Per cell of the 8^3 block at `origin` (bit z of row x * 8 + y): whether a displaced element
/// lies within Chebyshev distance 2 of it (what dilateActiveValues with NN_FACE_EDGE_VERTEX
/// twice marks on the displaced elements); a cell without one is its rest cube. From a 12^3
/// window of the field: rows of 12 z bits dilated by shifts, then rows ORed along y and x.
std::array<uint8_t, 64> nearDisplaced(const DenseField& f, const Coord& origin) {
    std::array<uint16_t, 144> window{};  // x * 12 + y, bit k: z = origin.z - 2 + k
    for (int x = 0; x < 12; ++x)
        for (int y = 0; y < 12; ++y) {
            uint16_t row = 0;
            for (int z = 0; z < 12; ++z) {
                const Coord c = origin.offsetBy(x - 2, y - 2, z - 2);
                if (f.inside(c) && f.displaced[f.index(c)]) row |= uint16_t(1u << z);
            }
            window[size_t(x * 12 + y)] =
                uint16_t(row | (row << 1) | (row << 2) | (row >> 1) | (row >> 2));
        }
    std::array<uint16_t, 96> alongY{};  // x * 8 + y (output y), still 12 x
    for (int x = 0; x < 12; ++x)
        for (int y = 0; y < 8; ++y) {
            uint16_t m = 0;
            for (int k = 0; k < 5; ++k) m |= window[size_t(x * 12 + y + k)];
            alongY[size_t(x * 8 + y)] = m;
        }
    std::array<uint8_t, 64> out{};
    for (int x = 0; x < 8; ++x)
        for (int y = 0; y < 8; ++y) {
            uint16_t m = 0;
            for (int k = 0; k < 5; ++k) m |= alongY[size_t((x + k) * 8 + y)];
            out[size_t(x * 8 + y)] = uint8_t(m >> 2);  // bits 2..9: z = origin.z .. + 7
        }
    return out;
}

}  // namespace
}  // namespace vitreo::core::impl
