// The density export (core/GridExport.h: exportDensity, DensityExporter): every deformed
// element cell rasterised onto the voxel centres it covers, on all threads, summed in element
// order; the exporter keeps each block's claims between calls and recomputes what changed.
#include <openvdb/tools/Morphology.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <bitset>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "core/GridExport.h"
#include "core/impl/DeformedCell.h"

namespace vitreo::core {

using namespace impl;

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

// Arrays a call fills from scratch, kept so that the next call reuses their memory instead of
// faulting in fresh pages (tens of megabytes a frame for the default eye).
struct Scratch {
    DenseField dense;
    std::vector<float> total, count;
    std::vector<double> blockMass;
};

// What DensityExporter keeps between calls: every block's claims, the blocks to compute, the
// scratch arrays, and the dense field with the elements that changed since it was filled.
struct ClaimReuse {
    std::vector<std::vector<Claim>> claims;
    std::vector<uint32_t> todo;
    Scratch scratch;
    bool denseCurrent = false;  ///< scratch.dense holds the last call's lattice
    std::vector<std::pair<uint32_t, Coord3>> changed;  ///< elements and their rest voxels
};

openvdb::FloatGrid::Ptr rasterise(const Lattice& lattice, const DensityExportOptions& options,
                                  ClaimReuse* reuse) {
    // The displacements on a dense box when the lattice fills its box well enough, else on a
    // grid; both give the same values, and the same bytes below.
    Scratch ownScratch;
    Scratch& scratch = reuse ? reuse->scratch : ownScratch;
    const DenseField* dense = nullptr;
    if (options.denseBox && reuse && reuse->denseCurrent) {
        for (const auto& [e, r] : reuse->changed) setDenseElement(lattice, scratch.dense, e, r);
        dense = &scratch.dense;
    } else if (options.denseBox && denseField(lattice, scratch.dense)) {
        dense = &scratch.dense;
    }
    if (reuse) reuse->denseCurrent = dense != nullptr;
    const openvdb::Vec3fGrid::Ptr disp = dense ? nullptr : indexDisplacement(lattice);
    // A cell's corners depend on the displacements within two voxels of it (the corner means
    // and, at the boundary, their one-sided gradients). Where none of those moved the cell is
    // its rest cube: it claims its own voxel centre alone, with J = 1 exactly, which is what
    // the inversion below computes for it, so it is written directly (the same float sums in
    // the same order). Most of the gel is at rest in a frame.
    openvdb::BoolGrid::Ptr nearMoved;
    if (options.fastPaths && !dense) {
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
            cell.prepare();
            const CellOutsideTest outsideTest(cell);
            const float rho = lattice.density(e);
            constexpr double kEps = 1e-6;
            for (int i = static_cast<int>(std::ceil(lo[0] - kEps)); i <= std::floor(hi[0] + kEps);
                 ++i) {
                for (int j = static_cast<int>(std::ceil(lo[1] - kEps));
                     j <= std::floor(hi[1] + kEps); ++j) {
                    for (int k = static_cast<int>(std::ceil(lo[2] - kEps));
                         k <= std::floor(hi[2] + kEps); ++k) {
                        const double q[3] = {double(i), double(j), double(k)};
                        // Rounding in the test is far below its margin; a point it rejects is
                        // one the inversion below would not accept either.
                        if (outsideTest.outside(q, 1e-4)) continue;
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
                CornerField<DenseLookup> corners(DenseLookup{dense});
                for (size_t i = range.begin(); i < range.end(); ++i) {
                    const Coord3& o = blocks[todo[i]].origin;
                    const Coord origin(o[0], o[1], o[2]);
                    const std::array<uint8_t, 64> near = options.fastPaths
                                                             ? nearDisplaced(*dense, origin)
                                                             : std::array<uint8_t, 64>{};
                    auto atRest = [&](const Coord& c) {
                        const Coord l = c - origin;
                        return options.fastPaths &&
                               !((near[size_t(l.x() * 8 + l.y())] >> l.z()) & 1);
                    };
                    claimBlock(todo[i], corners, cache, atRest);
                }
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
            std::vector<float>& total = scratch.total;
            std::vector<float>& count = scratch.count;
            total.assign(volume, 0.0f);
            count.assign(volume, 0.0f);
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
            // Each leaf's voxels from its own part of the box: the leaves in parallel, added to
            // the tree in one order afterwards.
            using Leaf = openvdb::FloatTree::LeafNodeType;
            const int leavesY = int(ny / 8), leavesZ = int(nz / 8);
            const int leavesX = (hi.x() - lo.x() + 1) / 8;
            std::vector<Leaf*> leaves(size_t(leavesX) * size_t(leavesY) * size_t(leavesZ), nullptr);
            tbb::parallel_for(
                tbb::blocked_range<size_t>(0, leaves.size(), 8),
                [&](const tbb::blocked_range<size_t>& range) {
                    for (size_t l = range.begin(); l < range.end(); ++l) {
                        const int lz = int(l % size_t(leavesZ)),
                                  ly = int(l / size_t(leavesZ) % size_t(leavesY));
                        const int lx = int(l / (size_t(leavesZ) * size_t(leavesY)));
                        const Coord origin = lo.offsetBy(8 * lx, 8 * ly, 8 * lz);
                        Leaf* leaf = nullptr;
                        for (int i = 0; i < 8; ++i)
                            for (int j = 0; j < 8; ++j) {
                                const size_t row = at(origin.offsetBy(i, j, 0));
                                for (int k = 0; k < 8; ++k) {
                                    if (count[row + size_t(k)] == 0.0f) continue;
                                    if (!leaf) leaf = new Leaf(origin, 0.0f, false);
                                    leaf->setValueOn(
                                        Leaf::coordToOffset(origin.offsetBy(i, j, k)),
                                        total[row + size_t(k)] / count[row + size_t(k)]);
                                }
                            }
                        leaves[l] = leaf;
                    }
                });
            for (Leaf* leaf : leaves)
                if (leaf) sum->tree().addLeaf(leaf);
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
        // The rest mass and the sampled mass as sums of per-block and per-leaf sums, added in
        // block and tree order: the same doubles whatever the thread count, and the same for
        // both paths above (they make the same tree).
        std::vector<double>& blockMass = scratch.blockMass;
        blockMass.assign(blocks.size(), 0.0);
        tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks.size(), 16),
                          [&](const tbb::blocked_range<size_t>& range) {
                              for (size_t b = range.begin(); b < range.end(); ++b)
                                  lattice.forEachInBlock(b, [&](size_t e, const Coord3&) {
                                      if (!lattice.removed(e)) blockMass[b] += lattice.density(e);
                                  });
                          });
        double restMass = 0.0;
        for (const double m : blockMass) restMass += m;
        openvdb::tree::LeafManager<openvdb::FloatTree> leaves(sum->tree());
        std::vector<double> leafMass(leaves.leafCount(), 0.0);
        leaves.foreach ([&](const openvdb::FloatTree::LeafNodeType& leaf, size_t l) {
            for (auto it = leaf.cbeginValueOn(); it; ++it) leafMass[l] += *it;
        });
        double sampled = 0.0;
        for (const double m : leafMass) sampled += m;
        if (sampled > 0.0 && restMass > 0.0) {
            const double factor = restMass / sampled;
            leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, size_t) {
                for (auto it = leaf.beginValueOn(); it; ++it)
                    it.setValue(static_cast<float>(*it * factor));
            });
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
    std::vector<std::array<int32_t, 27>> neighbours;  // per block: the blocks around it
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
    auto& changed = s.reuse.changed;
    todo.clear();
    changed.clear();
    const bool full =
        !s.started || s.removed.size() != n || s.reuse.claims.size() != lattice.blocks().size();
    if (full) {
        for (size_t b = 0; b < lattice.blocks().size(); ++b) todo.push_back(uint32_t(b));
        s.reuse.denseCurrent = false;
    } else {
        // A cell's claims depend on the displacements and presence of the elements within two
        // voxels of it: the blocks that hold such a cell of a changed element are computed,
        // its own and, within two voxels of a block face, the neighbour across it.
        const std::vector<VoxelBlock>& blocks = lattice.blocks();
        if (s.neighbours.size() != blocks.size()) {
            s.neighbours.assign(blocks.size(), {});
            for (size_t b = 0; b < blocks.size(); ++b) {
                const Coord3& o = blocks[b].origin;
                for (int i = 0; i < 27; ++i)
                    s.neighbours[b][size_t(i)] =
                        lattice.blockAt({o[0] + 8 * (i / 9 - 1), o[1] + 8 * (i / 3 % 3 - 1),
                                         o[2] + 8 * (i % 3 - 1)});
            }
        }
        // Per block, on all threads: its changed elements and the 27 neighbours they reach;
        // then, in block order, the lists joined and the reached blocks marked.
        const float* x[3] = {lattice.positions(0), lattice.positions(1), lattice.positions(2)};
        std::vector<std::vector<std::pair<uint32_t, Coord3>>> blockChanged(blocks.size());
        std::vector<uint32_t> reaches(blocks.size(), 0);  // bit (i + 1) * 9 + (j + 1) * 3 + k + 1
        tbb::parallel_for(
            tbb::blocked_range<size_t>(0, blocks.size(), 8),
            [&](const tbb::blocked_range<size_t>& range) {
                for (size_t b = range.begin(); b < range.end(); ++b)
                    lattice.forEachInBlock(b, [&](size_t e, const Coord3& r) {
                        const bool gone = lattice.removed(e);
                        if (gone == bool(s.removed[e]) && x[0][e] == s.positions[0][e] &&
                            x[1][e] == s.positions[1][e] && x[2][e] == s.positions[2][e]) {
                            return;
                        }
                        blockChanged[b].emplace_back(uint32_t(e), r);
                        // Per axis: -1, 0 or +1 where the cube r +- 2 crosses into the next block.
                        int lo[3], hi[3];
                        for (int c = 0; c < 3; ++c) {
                            const int local = r[c] & 7;
                            lo[c] = local < 2 ? -1 : 0;
                            hi[c] = local > 5 ? 1 : 0;
                        }
                        for (int i = lo[0]; i <= hi[0]; ++i)
                            for (int j = lo[1]; j <= hi[1]; ++j)
                                for (int k = lo[2]; k <= hi[2]; ++k)
                                    reaches[b] |= 1u << ((i + 1) * 9 + (j + 1) * 3 + k + 1);
                    });
            });
        std::vector<uint8_t> dirty(blocks.size(), 0);
        for (size_t b = 0; b < blocks.size(); ++b) {
            changed.insert(changed.end(), blockChanged[b].begin(), blockChanged[b].end());
            for (int i = 0; i < 27; ++i) {
                const int32_t nb = s.neighbours[b][size_t(i)];
                if (((reaches[b] >> i) & 1) && nb >= 0) dirty[size_t(nb)] = 1;
            }
        }
        for (size_t b = 0; b < dirty.size(); ++b)
            if (dirty[b]) todo.push_back(uint32_t(b));
    }
    openvdb::FloatGrid::Ptr grid = rasterise(lattice, s.options, &s.reuse);
    // What the next call compares with: everything after a full pass, else what changed.
    if (full) {
        for (int c = 0; c < 3; ++c)
            s.positions[c].assign(lattice.positions(c), lattice.positions(c) + n);
        s.removed.resize(n);
        for (size_t e = 0; e < n; ++e) s.removed[e] = lattice.removed(e) ? 1 : 0;
    } else {
        for (const auto& [e, r] : changed) {
            for (int c = 0; c < 3; ++c) s.positions[c][e] = lattice.positions(c)[e];
            s.removed[e] = lattice.removed(e) ? 1 : 0;
        }
    }
    s.started = true;
    return grid;
}

}  // namespace vitreo::core
