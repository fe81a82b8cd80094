#include "core/GridExport.h"

#include <openvdb/Exceptions.h>
#include <openvdb/io/File.h>
#include <openvdb/tools/Morphology.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <bitset>
#include <cmath>
#include <ios>
#include <limits>
#include <optional>
#include <string>

#include "core/Error.h"

namespace vitreo::core {

namespace {

using openvdb::Coord;

/// Trilinear map of a hexahedral cell, corners indexed sx + 2 sy + 4 sz.
struct Cell {
    std::array<std::array<double, 3>, 8> p;

    void eval(const double u[3], double x[3], double jac[3][3]) const {
        for (int c = 0; c < 3; ++c) {
            x[c] = 0;
            jac[c][0] = jac[c][1] = jac[c][2] = 0;
        }
        for (int s = 0; s < 8; ++s) {
            const int sx = s & 1, sy = (s >> 1) & 1, sz = (s >> 2) & 1;
            const double wx = sx ? u[0] : 1 - u[0];
            const double wy = sy ? u[1] : 1 - u[1];
            const double wz = sz ? u[2] : 1 - u[2];
            const double dx = sx ? 1 : -1, dy = sy ? 1 : -1, dz = sz ? 1 : -1;
            for (int c = 0; c < 3; ++c) {
                x[c] += p[s][c] * wx * wy * wz;
                jac[c][0] += p[s][c] * dx * wy * wz;
                jac[c][1] += p[s][c] * wx * dy * wz;
                jac[c][2] += p[s][c] * wx * wy * dz;
            }
        }
    }
};

double det3(const double m[3][3]) {
    return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
           m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
           m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

/// Newton's method for X(u) = q; returns false if it does not converge.
bool invert(const Cell& cell, const double q[3], double u[3], double& jacobian) {
    u[0] = u[1] = u[2] = 0.5;
    for (int it = 0; it < 12; ++it) {
        double x[3], j[3][3];
        cell.eval(u, x, j);
        const double r[3] = {q[0] - x[0], q[1] - x[1], q[2] - x[2]};
        const double det = det3(j);
        jacobian = det;
        if (std::fabs(det) < 1e-12) return false;
        if (std::fabs(r[0]) + std::fabs(r[1]) + std::fabs(r[2]) < 1e-9) return true;
        // Cramer's rule for J du = r.
        for (int c = 0; c < 3; ++c) {
            double m[3][3];
            for (int a = 0; a < 3; ++a) {
                for (int b = 0; b < 3; ++b) m[a][b] = (b == c) ? r[a] : j[a][b];
            }
            u[c] += det3(m) / det;
        }
        if (std::fabs(u[0]) > 4 || std::fabs(u[1]) > 4 || std::fabs(u[2]) > 4) return false;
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
    bool probeValue(const Coord& c, openvdb::Vec3f& v) const {
        if (!field->inside(c)) return false;
        const size_t i = field->index(c);
        if (!field->present[i]) return false;
        v = field->disp[i];
        return true;
    }
};

/// The dense path is taken when the box holds at most this many voxels per element.
constexpr size_t kDenseVoxelsPerElement = 8;

/// The lattice's block box, or nothing when the lattice is too sparse for a dense field.
std::optional<DenseField> denseField(const Lattice& lattice) {
    const std::vector<VoxelBlock>& blocks = lattice.blocks();
    if (blocks.empty()) return std::nullopt;
    Coord lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
    for (const VoxelBlock& b : blocks) {
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], b.origin[c]);
            hi[c] = std::max(hi[c], b.origin[c] + 7);
        }
    }
    const size_t volume =
        size_t(hi.x() - lo.x() + 1) * size_t(hi.y() - lo.y() + 1) * size_t(hi.z() - lo.z() + 1);
    if (volume > kDenseVoxelsPerElement * std::max<size_t>(lattice.activeCount(), 1))
        return std::nullopt;
    DenseField f;
    f.lo = lo;
    f.hi = hi;
    f.ny = hi.y() - lo.y() + 1;
    f.nz = hi.z() - lo.z() + 1;
    f.disp.assign(volume, openvdb::Vec3f(0.0f));
    f.present.assign(volume, 0);
    lattice.forEachElement([&](size_t e, const Coord3& r) {
        if (lattice.removed(e)) return;
        const Vec3f p = lattice.position(e);
        const size_t i = f.index(Coord(r[0], r[1], r[2]));
        f.present[i] = 1;
        f.disp[i] = openvdb::Vec3f(p[0] - float(r[0]), p[1] - float(r[1]), p[2] - float(r[2]));
    });
    return f;
}

/// Voxels of the field within Chebyshev distance 2 of a displaced element (what
/// dilateActiveValues with NN_FACE_EDGE_VERTEX twice marks): a cube, so a running window of
/// 5 along each axis in turn.
std::vector<uint8_t> nearMovedMask(const DenseField& f) {
    const size_t n[3] = {size_t(f.hi.x() - f.lo.x() + 1), size_t(f.ny), size_t(f.nz)};
    std::vector<uint8_t> mask(f.present.size(), 0), tmp(f.present.size(), 0);
    for (size_t i = 0; i < mask.size(); ++i)
        mask[i] = f.present[i] && f.disp[i] != openvdb::Vec3f(0.0f);
    const size_t stride[3] = {n[1] * n[2], n[2], 1};
    for (int axis = 0; axis < 3; ++axis) {
        const size_t len = n[axis], step = stride[axis];
        // Every line along `axis`: its start runs over the other two axes.
        const int a = (axis + 1) % 3, b = (axis + 2) % 3;
        for (size_t ia = 0; ia < n[a]; ++ia)
            for (size_t ib = 0; ib < n[b]; ++ib) {
                const size_t start = ia * stride[a] + ib * stride[b];
                int inWindow = 0;  // ones among positions [at - 2, at + 2] seen so far
                for (size_t at = 0; at < len + 2; ++at) {
                    if (at < len) inWindow += mask[start + at * step];
                    if (at >= 5) inWindow -= mask[start + (at - 5) * step];
                    if (at >= 2) tmp[start + (at - 2) * step] = inWindow > 0;
                }
            }
        mask.swap(tmp);
    }
    return mask;
}

}  // namespace

openvdb::math::Transform::Ptr transformOf(const Lattice& lattice) {
    const auto& m = lattice.worldFromIndex();
    openvdb::Mat4d mat;
    for (int r = 0; r < 4; ++r) {
        for (int c = 0; c < 4; ++c) mat(r, c) = m[r * 4 + c];
    }
    // OpenVDB's affine map rejects a matrix whose last column is not (0, 0, 0, 1) and a
    // (nearly) singular one (ArithmeticError); Lattice::fromBlocks checks only finiteness.
    try {
        return openvdb::math::Transform::createLinearTransform(mat);
    } catch (const openvdb::Exception& e) {
        throw ValueError(
            std::string("the lattice's index-to-world transform is not an invertible affine "
                        "map (OpenVDB: ") +
            e.what() + ")");
    }
}

namespace {

// A corner is shared by the 8 cells around it: its displacement is computed once per block of
// 8^3 elements (the block's 9^3 corners, from origin - 1 to origin + 7 on each axis; the
// lattice's blocks are 8-aligned), in the same arithmetic, when a cell first asks for it.
struct CornerCache {
    Coord origin{std::numeric_limits<int>::min()};
    std::array<openvdb::Vec3d, 729> value;
    std::bitset<729> known;
};

// Each element's claims (voxel, density / J), computed block by block on all threads, then
// summed in element order on one: the same sums in the same order as one thread.
struct Claim {
    Coord ijk;
    float value;
};

// What DensityExporter keeps between calls: every block's claims, and the blocks to compute.
struct ClaimReuse {
    std::vector<std::vector<Claim>> claims;
    std::vector<uint32_t> todo;
};

openvdb::FloatGrid::Ptr rasterise(const Lattice& lattice, const DensityExportOptions& options,
                                  ClaimReuse* reuse) {
    // The displacements on a dense box when the lattice fills its box well enough, else on a
    // grid; both give the same values, and the same bytes below.
    const std::optional<DenseField> dense = options.denseBox ? denseField(lattice) : std::nullopt;
    const openvdb::Vec3fGrid::Ptr disp = dense ? nullptr : indexDisplacement(lattice);
    // A cell's corners depend on the displacements within two voxels of it (the corner means
    // and, at the boundary, their one-sided gradients). Where none of those moved the cell is
    // its rest cube: it claims its own voxel centre alone, with J = 1 exactly, which is what
    // the inversion below computes for it, so it is written directly (the same float sums in
    // the same order). Most of the gel is at rest in a frame.
    openvdb::BoolGrid::Ptr nearMoved;
    std::vector<uint8_t> nearMovedDense;
    if (options.fastPaths && dense) {
        nearMovedDense = nearMovedMask(*dense);
    } else if (options.fastPaths) {
        nearMoved = openvdb::BoolGrid::create(false);
        auto movedAcc = nearMoved->getAccessor();
        for (auto it = disp->cbeginValueOn(); it; ++it)
            if (*it != openvdb::Vec3f(0.0f)) movedAcc.setValueOn(it.getCoord(), true);
        openvdb::tools::dilateActiveValues(nearMoved->tree(), 2,
                                           openvdb::tools::NN_FACE_EDGE_VERTEX,
                                           openvdb::tools::IGNORE_TILES);
    }
    const std::vector<VoxelBlock>& blocks = lattice.blocks();
    std::vector<std::vector<Claim>> ownClaims;
    std::vector<std::vector<Claim>>& blockClaims = reuse ? reuse->claims : ownClaims;
    blockClaims.resize(blocks.size());
    // The blocks to compute: all, or those the caller found changed.
    std::vector<uint32_t> allBlocks;
    if (!reuse) {
        allBlocks.resize(blocks.size());
        for (size_t b = 0; b < blocks.size(); ++b) allBlocks[b] = uint32_t(b);
    }
    const std::vector<uint32_t>& todo = reuse ? reuse->todo : allBlocks;
    // `atRest(ijk)`: the cell of the element at rest voxel ijk is its rest cube.
    auto claimBlock = [&](size_t b, auto& corners, CornerCache& cache, auto&& atRest) {
        std::vector<Claim>& out = blockClaims[b];
        out.clear();
        auto cornerAt = [&](const Coord& blockOrigin, const Coord& lower) -> openvdb::Vec3d {
            if (!options.fastPaths) return corners.displacement(lower);
            if (blockOrigin != cache.origin) {
                cache.origin = blockOrigin;
                cache.known.reset();
            }
            const Coord o = lower - blockOrigin.offsetBy(-1);  // each in [0, 8]
            const int index = (o.x() * 9 + o.y()) * 9 + o.z();
            if (!cache.known[index]) {
                cache.value[index] = corners.displacement(lower);
                cache.known.set(index);
            }
            return cache.value[index];
        };
        lattice.forEachInBlock(b, [&](size_t e, const Coord3& r) {
            if (lattice.removed(e)) return;
            if (atRest(Coord(r[0], r[1], r[2]))) {
                out.push_back({Coord(r[0], r[1], r[2]), lattice.density(e)});
                return;
            }
            Cell cell;
            double lo[3] = {1e30, 1e30, 1e30}, hi[3] = {-1e30, -1e30, -1e30};
            for (int s = 0; s < 8; ++s) {
                const int sx = s & 1, sy = (s >> 1) & 1, sz = (s >> 2) & 1;
                const openvdb::Vec3d d =
                    cornerAt(Coord(r[0] & ~7, r[1] & ~7, r[2] & ~7),
                             Coord(r[0] + sx - 1, r[1] + sy - 1, r[2] + sz - 1));
                const double rest[3] = {r[0] + sx - 0.5, r[1] + sy - 0.5, r[2] + sz - 0.5};
                for (int c = 0; c < 3; ++c) {
                    cell.p[s][c] = rest[c] + d[c];
                    lo[c] = std::min(lo[c], cell.p[s][c]);
                    hi[c] = std::max(hi[c], cell.p[s][c]);
                }
            }
            const float rho = lattice.density(e);
            constexpr double kEps = 1e-6;
            for (int i = static_cast<int>(std::ceil(lo[0] - kEps)); i <= std::floor(hi[0] + kEps);
                 ++i) {
                for (int j = static_cast<int>(std::ceil(lo[1] - kEps));
                     j <= std::floor(hi[1] + kEps); ++j) {
                    for (int k = static_cast<int>(std::ceil(lo[2] - kEps));
                         k <= std::floor(hi[2] + kEps); ++k) {
                        const double q[3] = {double(i), double(j), double(k)};
                        double u[3], jac = 1.0;
                        if (!invert(cell, q, u, jac)) continue;
                        if (u[0] < -kEps || u[0] > 1 + kEps || u[1] < -kEps || u[1] > 1 + kEps ||
                            u[2] < -kEps || u[2] > 1 + kEps) {
                            continue;
                        }
                        // Local volume ratio; an inverted cell (limits do not allow it) counts
                        // by magnitude rather than producing negative density.
                        const double ratio = std::max(std::fabs(jac), 1e-3);
                        out.push_back({Coord(i, j, k), static_cast<float>(rho / ratio)});
                    }
                }
            }
        });
    };
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, todo.size(), 4),
        [&](const tbb::blocked_range<size_t>& range) {
            CornerCache cache;
            if (dense) {
                CornerField<DenseLookup> corners(DenseLookup{&*dense});
                auto atRest = [&](const Coord& c) {
                    return options.fastPaths && !nearMovedDense[dense->index(c)];
                };
                for (size_t i = range.begin(); i < range.end(); ++i)
                    claimBlock(todo[i], corners, cache, atRest);
                return;
            }
            CornerField<openvdb::Vec3fGrid::ConstAccessor> corners(disp->getConstAccessor());
            std::optional<openvdb::BoolGrid::ConstAccessor> nearMovedAcc;
            if (nearMoved) nearMovedAcc.emplace(nearMoved->getConstAccessor());
            auto atRest = [&](const Coord& c) {
                return nearMovedAcc && !nearMovedAcc->isValueOn(c);
            };
            for (size_t i = range.begin(); i < range.end(); ++i)
                claimBlock(todo[i], corners, cache, atRest);
        });
    // Sum and number of claims per voxel centre, then their mean: in element order, on a dense
    // box over the claims for a compact lattice, else through grid accessors (same floats).
    auto sum = openvdb::FloatGrid::create(0.0f);
    double restMass = 0.0;
    lattice.forEachElement([&](size_t e, const Coord3&) {
        if (!lattice.removed(e)) restMass += lattice.density(e);
    });
    if (dense) {
        Coord lo(std::numeric_limits<int>::max()), hi(std::numeric_limits<int>::min());
        for (const std::vector<Claim>& list : blockClaims)
            for (const Claim& c : list) {
                lo = openvdb::Coord::minComponent(lo, c.ijk);
                hi = openvdb::Coord::maxComponent(hi, c.ijk);
            }
        if (lo.x() <= hi.x()) {
            // Leaf-aligned, so that whole leaves are filled one after another.
            lo = Coord(lo.x() & ~7, lo.y() & ~7, lo.z() & ~7);
            hi = Coord(hi.x() | 7, hi.y() | 7, hi.z() | 7);
            const size_t ny = size_t(hi.y() - lo.y() + 1), nz = size_t(hi.z() - lo.z() + 1);
            const size_t volume = size_t(hi.x() - lo.x() + 1) * ny * nz;
            std::vector<float> total(volume, 0.0f), count(volume, 0.0f);
            auto at = [&](const Coord& c) {
                return (size_t(c.x() - lo.x()) * ny + size_t(c.y() - lo.y())) * nz +
                       size_t(c.z() - lo.z());
            };
            for (const std::vector<Claim>& list : blockClaims)
                for (const Claim& c : list) {
                    const size_t i = at(c.ijk);
                    total[i] = total[i] + c.value;
                    count[i] = count[i] + 1.0f;
                }
            auto& tree = sum->tree();
            for (int x = lo.x(); x <= hi.x(); x += 8)
                for (int y = lo.y(); y <= hi.y(); y += 8)
                    for (int z = lo.z(); z <= hi.z(); z += 8) {
                        openvdb::FloatTree::LeafNodeType* leaf = nullptr;
                        for (int i = 0; i < 8; ++i)
                            for (int j = 0; j < 8; ++j) {
                                const size_t row = at(Coord(x + i, y + j, z));
                                for (int k = 0; k < 8; ++k) {
                                    if (count[row + size_t(k)] == 0.0f) continue;
                                    if (!leaf) leaf = tree.touchLeaf(Coord(x, y, z));
                                    leaf->setValueOn(
                                        openvdb::FloatTree::LeafNodeType::coordToOffset(
                                            Coord(x + i, y + j, z + k)),
                                        total[row + size_t(k)] / count[row + size_t(k)]);
                                }
                            }
                    }
        }
    } else {
        auto claims = openvdb::FloatGrid::create(0.0f);
        auto sumAcc = sum->getAccessor();
        auto claimAcc = claims->getAccessor();
        for (const std::vector<Claim>& list : blockClaims) {
            for (const Claim& c : list) {
                sumAcc.setValue(c.ijk, sumAcc.getValue(c.ijk) + c.value);
                claimAcc.setValue(c.ijk, claimAcc.getValue(c.ijk) + 1.0f);
            }
        }
        for (auto it = sum->tree().beginValueOn(); it; ++it) {
            const float n = claimAcc.getValue(it.getCoord());
            it.setValue(*it / n);
        }
    }
    if (options.conserveMass) {
        double sampled = 0.0;
        for (auto it = sum->tree().cbeginValueOn(); it; ++it) sampled += *it;
        if (sampled > 0.0 && restMass > 0.0) {
            const double factor = restMass / sampled;
            for (auto it = sum->tree().beginValueOn(); it; ++it) {
                it.setValue(static_cast<float>(*it * factor));
            }
        }
    }
    sum->setTransform(transformOf(lattice));
    sum->setName("density");
    sum->setGridClass(openvdb::GRID_FOG_VOLUME);
    return sum;
}

}  // namespace

openvdb::FloatGrid::Ptr exportDensity(const Lattice& lattice, const DensityExportOptions& options) {
    return rasterise(lattice, options, nullptr);
}

struct DensityExporter::State {
    DensityExportOptions options;
    ClaimReuse reuse;
    std::array<std::vector<float>, 3> positions;  // at the last call
    std::vector<uint8_t> removed;
    bool started = false;
};

DensityExporter::DensityExporter(DensityExportOptions options) : state_(std::make_unique<State>()) {
    state_->options = options;
}

DensityExporter::~DensityExporter() = default;

size_t DensityExporter::lastBlocksComputed() const {
    return state_->reuse.todo.size();
}

openvdb::FloatGrid::Ptr DensityExporter::exportDensity(const Lattice& lattice) {
    State& s = *state_;
    const size_t n = lattice.size();
    std::vector<uint32_t>& todo = s.reuse.todo;
    todo.clear();
    if (!s.started || s.removed.size() != n || s.reuse.claims.size() != lattice.blocks().size()) {
        for (size_t b = 0; b < lattice.blocks().size(); ++b) todo.push_back(uint32_t(b));
    } else {
        // A cell's claims depend on the displacements and presence of the elements within two
        // voxels of it: the blocks that hold such a cell of a changed element are computed.
        std::vector<uint8_t> dirty(lattice.blocks().size(), 0);
        const float* x[3] = {lattice.positions(0), lattice.positions(1), lattice.positions(2)};
        lattice.forEachElement([&](size_t e, const Coord3& r) {
            const bool gone = lattice.removed(e);
            if (gone == bool(s.removed[e]) && x[0][e] == s.positions[0][e] &&
                x[1][e] == s.positions[1][e] && x[2][e] == s.positions[2][e]) {
                return;
            }
            for (int dx = -2; dx <= 2; dx += 4)
                for (int dy = -2; dy <= 2; dy += 4)
                    for (int dz = -2; dz <= 2; dz += 4) {
                        // The corners of the cube r +- 2 reach every block it touches.
                        const int32_t b = lattice.blockAt({r[0] + dx, r[1] + dy, r[2] + dz});
                        if (b >= 0) dirty[size_t(b)] = 1;
                    }
            if (const int32_t b = lattice.blockAt(r); b >= 0) dirty[size_t(b)] = 1;
        });
        for (size_t b = 0; b < dirty.size(); ++b)
            if (dirty[b]) todo.push_back(uint32_t(b));
    }
    openvdb::FloatGrid::Ptr grid = rasterise(lattice, s.options, &s.reuse);
    for (int c = 0; c < 3; ++c)
        s.positions[c].assign(lattice.positions(c), lattice.positions(c) + n);
    s.removed.resize(n);
    for (size_t e = 0; e < n; ++e) s.removed[e] = lattice.removed(e) ? 1 : 0;
    s.started = true;
    return grid;
}

openvdb::Vec3fGrid::Ptr exportDisplacement(const Lattice& lattice) {
    const auto& m = lattice.worldFromIndex();
    auto grid = openvdb::Vec3fGrid::create(openvdb::Vec3f(0.0f));
    auto acc = grid->getAccessor();
    lattice.forEachElement([&](size_t e, const Coord3& r) {
        if (lattice.removed(e)) return;
        const Vec3f p = lattice.position(e);
        const Vec3f d{p[0] - float(r[0]), p[1] - float(r[1]), p[2] - float(r[2])};
        // Row-vector convention: world offset = [dx dy dz] * M (linear part).
        openvdb::Vec3f w;
        for (int c = 0; c < 3; ++c) {
            w[c] =
                static_cast<float>(d[0] * m[0 * 4 + c] + d[1] * m[1 * 4 + c] + d[2] * m[2 * 4 + c]);
        }
        acc.setValue(Coord(r[0], r[1], r[2]), w);
    });
    grid->setTransform(transformOf(lattice));
    grid->setName("displacement");
    grid->setVectorType(openvdb::VEC_CONTRAVARIANT_RELATIVE);
    return grid;
}

openvdb::Int32Grid::Ptr exportMaterial(const Lattice& lattice) {
    auto grid = openvdb::Int32Grid::create(-1);
    auto acc = grid->getAccessor();
    lattice.forEachElement([&](size_t e, const Coord3& r) {
        if (lattice.removed(e)) return;
        acc.setValue(Coord(r[0], r[1], r[2]), lattice.materialIndex(e));
    });
    grid->setTransform(transformOf(lattice));
    grid->setName("material");
    return grid;
}

openvdb::Int32Grid::Ptr exportTorn(const Lattice& lattice) {
    auto grid = openvdb::Int32Grid::create(0);
    auto acc = grid->getAccessor();
    if (lattice.tornLinks() > 0) {
        lattice.forEachElement([&](size_t e, const Coord3& r) {
            if (lattice.removed(e) || lattice.tornMask(e) == 0) return;
            acc.setValue(Coord(r[0], r[1], r[2]), lattice.tornMask(e));
        });
    }
    grid->setTransform(transformOf(lattice));
    grid->setName("torn");
    return grid;
}

void writeVdb(const Lattice& lattice, const std::string& path,
              const DensityExportOptions& options) {
    openvdb::initialize();
    openvdb::GridPtrVec grids;
    grids.push_back(exportDensity(lattice, options));
    grids.push_back(exportDisplacement(lattice));
    grids.push_back(exportMaterial(lattice));
    // OpenVDB reports a file it cannot open or write as openvdb::IoError, the stream below it
    // as std::ios_base::failure.
    try {
        openvdb::io::File file(path);
        file.write(grids);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw IoError(path + ": cannot write the .vdb file (OpenVDB: " + e.what() + ")");
    } catch (const std::ios_base::failure& e) {
        throw IoError(path + ": cannot write the .vdb file (" + e.what() + ")");
    }
}

double gridMass(const openvdb::FloatGrid& grid) {
    double sum = 0.0;
    for (auto it = grid.tree().cbeginValueOn(); it; ++it) sum += *it;
    const openvdb::Vec3d vs = grid.voxelSize();
    return sum * vs.x() * vs.y() * vs.z();
}

}  // namespace vitreo::core
