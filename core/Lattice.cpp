#include "core/Lattice.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <sstream>

#include "core/Error.h"

namespace vitreo::core {

namespace {

inline int localBit(int j, int k) {
    return ((j & 7) << 3) | (k & 7);
}
inline int localWord(int i) {
    return i & 7;
}

template <class T>
size_t capacityBytes(const std::vector<T>& v) {
    return v.capacity() * sizeof(T);
}

}  // namespace

uint64_t Lattice::blockKey(const Coord3& ijk) {
    auto part = [](int32_t v) { return static_cast<uint64_t>((v >> 3) + (1 << 20)) & 0x1FFFFF; };
    return (part(ijk[0]) << 42) | (part(ijk[1]) << 21) | part(ijk[2]);
}

Lattice Lattice::fromBlocks(std::vector<VoxelBlock> blocks, std::vector<float> density,
                            std::vector<uint16_t> material, MaterialTable materials,
                            const std::array<double, 16>& worldFromIndex) {
    size_t count = 0;
    for (const VoxelBlock& b : blocks) {
        for (uint64_t w : b.mask) count += static_cast<size_t>(std::popcount(w));
    }
    if (count == 0) throw ValueError("cannot build a lattice: the grid has no active voxels");
    if (count >= kMaxElements) {
        throw ValueError("cannot build a lattice: " + std::to_string(count) +
                         " active voxels exceed the limit of " + std::to_string(kMaxElements));
    }
    if (density.size() != count || material.size() != count) {
        std::ostringstream msg;
        msg << "cannot build a lattice: " << count << " active voxels but " << density.size()
            << " densities and " << material.size() << " material indices";
        throw ValueError(msg.str());
    }
    for (size_t e = 0; e < count; ++e) {
        if (!std::isfinite(density[e])) {
            throw ValueError("cannot build a lattice: density of element " + std::to_string(e) +
                             " is not finite");
        }
        if (material[e] >= materials.size()) {
            std::ostringstream msg;
            msg << "cannot build a lattice: material index " << material[e] << " of element " << e
                << " is not in the material table (" << materials.size() << " entries)";
            throw ValueError(msg.str());
        }
    }
    for (const double v : worldFromIndex) {
        if (!std::isfinite(v)) throw ValueError("cannot build a lattice: transform not finite");
    }

    Lattice lat;
    lat.blockIndex_.reserve(blocks.size());
    lat.blockWordBase_.resize(blocks.size());
    uint32_t base = 0;
    for (size_t b = 0; b < blocks.size(); ++b) {
        const Coord3& o = blocks[b].origin;
        if ((o[0] & 7) || (o[1] & 7) || (o[2] & 7)) {
            std::ostringstream msg;
            msg << "cannot build a lattice: block origin (" << o[0] << ", " << o[1] << ", " << o[2]
                << ") is not a multiple of 8";
            throw ValueError(msg.str());
        }
        for (int c = 0; c < 3; ++c) {
            if (o[c] < -(1 << 23) || o[c] >= (1 << 23)) {
                throw ValueError("cannot build a lattice: voxel coordinates beyond +-2^23");
            }
        }
        if (!lat.blockIndex_.emplace(blockKey(o), static_cast<uint32_t>(b)).second) {
            throw ValueError("cannot build a lattice: duplicate voxel block");
        }
        for (int w = 0; w < 8; ++w) {
            lat.blockWordBase_[b][w] = base;
            base += static_cast<uint32_t>(std::popcount(blocks[b].mask[w]));
        }
    }

    lat.blocks_ = std::move(blocks);
    lat.density_ = std::move(density);
    // One leading element before element 0 (see Lattice.h: a missing neighbour, index -1,
    // reads a NaN position and material 0).
    lat.material_.assign(material.size() + 1, 0);
    std::copy(material.begin(), material.end(), lat.material_.begin() + 1);
    lat.materials_ = std::move(materials);
    lat.worldFromIndex_ = worldFromIndex;
    lat.flags_.assign(count, 0);  // defines size()
    for (int c = 0; c < 3; ++c) {
        lat.pos_[c].assign(count + 1, std::numeric_limits<float>::quiet_NaN());
    }
    lat.resetPositions();
    lat.buildNeighbours();
    return lat;
}

Lattice Lattice::fromImage(std::span<const float> gray, int width, int height,
                           MaterialTable materials, ValueMeaning meaning) {
    if (width <= 0 || height <= 0) {
        throw ValueError("cannot build a lattice from an empty image (" + std::to_string(width) +
                         " x " + std::to_string(height) + ")");
    }
    if (gray.size() != static_cast<size_t>(width) * static_cast<size_t>(height)) {
        throw ValueError("image buffer holds " + std::to_string(gray.size()) +
                         " values, expected width * height = " +
                         std::to_string(static_cast<size_t>(width) * height));
    }
    for (size_t p = 0; p < gray.size(); ++p) {
        if (!std::isfinite(gray[p])) {
            throw ValueError("image pixel (" + std::to_string(p % width) + ", " +
                             std::to_string(p / width) + ") is not finite");
        }
    }
    std::vector<VoxelBlock> blocks;
    std::vector<float> density;
    std::vector<uint16_t> material;
    density.reserve(gray.size());
    material.reserve(gray.size());
    // Blocks of 8x8 pixels, one voxel thick (k = 0): word = x & 7, bit = (y & 7) * 8.
    for (int bx = 0; bx < width; bx += 8) {
        for (int by = 0; by < height; by += 8) {
            VoxelBlock block;
            block.origin = {bx, by, 0};
            for (int x = bx; x < std::min(bx + 8, width); ++x) {
                for (int y = by; y < std::min(by + 8, height); ++y) {
                    block.mask[x & 7] |= uint64_t{1} << ((y & 7) << 3);
                }
            }
            // Element order inside a block is word (x) then bit (y).
            for (int x = bx; x < std::min(bx + 8, width); ++x) {
                for (int y = by; y < std::min(by + 8, height); ++y) {
                    const float v = gray[static_cast<size_t>(y) * width + x];
                    density.push_back(v);
                    material.push_back(materials.indexForSoftness(
                        meaning == ValueMeaning::Softness ? v : 1.0f - v));
                }
            }
            blocks.push_back(block);
        }
    }
    return fromBlocks(std::move(blocks), std::move(density), std::move(material),
                      std::move(materials), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1});
}

void Lattice::buildNeighbours() {
    nbr_.assign(size() * kDirections, kNone);
    const int step[kDirections][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                      {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, blocks_.size(), 16),
        [&](const tbb::blocked_range<size_t>& r) {
            for (size_t b = r.begin(); b != r.end(); ++b) {
                forEachInBlock(b, [&](size_t e, const Coord3& p) {
                    for (int d = 0; d < kDirections; ++d) {
                        nbr_[e * kDirections + d] =
                            find({p[0] + step[d][0], p[1] + step[d][1], p[2] + step[d][2]});
                    }
                });
            }
        });
}

Coord3 Lattice::restCoord(size_t e) const {
    // Last block whose first element is <= e, then the word, then the bit of that rank.
    size_t lo = 0, hi = blocks_.size();
    while (hi - lo > 1) {
        const size_t mid = (lo + hi) / 2;
        if (blockWordBase_[mid][0] <= e) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    const VoxelBlock& block = blocks_[lo];
    int w = 7;
    while (w > 0 && (blockWordBase_[lo][w] > e || block.mask[w] == 0)) --w;
    uint64_t m = block.mask[w];
    for (uint32_t r = static_cast<uint32_t>(e) - blockWordBase_[lo][w]; r > 0; --r) m &= m - 1;
    const int bit = std::countr_zero(m);
    return {block.origin[0] + w, block.origin[1] + (bit >> 3), block.origin[2] + (bit & 7)};
}

int32_t Lattice::blockAt(const Coord3& ijk) const {
    const auto it = blockIndex_.find(blockKey(ijk));
    if (it == blockIndex_.end()) return kNone;
    const Coord3& o = blocks_[it->second].origin;
    for (int c = 0; c < 3; ++c)
        if (ijk[c] - o[c] < 0 || ijk[c] - o[c] > 7) return kNone;
    return static_cast<int32_t>(it->second);
}

int32_t Lattice::find(const Coord3& ijk) const {
    const auto it = blockIndex_.find(blockKey(ijk));
    if (it == blockIndex_.end()) return kNone;
    const uint32_t b = it->second;
    const Coord3& o = blocks_[b].origin;
    if (ijk[0] - o[0] < 0 || ijk[0] - o[0] > 7 || ijk[1] - o[1] < 0 || ijk[1] - o[1] > 7 ||
        ijk[2] - o[2] < 0 || ijk[2] - o[2] > 7) {
        return kNone;  // key collision beyond the supported coordinate range
    }
    const int w = localWord(ijk[0]);
    const int bit = localBit(ijk[1], ijk[2]);
    const uint64_t word = blocks_[b].mask[w];
    if (!((word >> bit) & 1)) return kNone;
    const uint32_t e = blockWordBase_[b][w] +
                       static_cast<uint32_t>(std::popcount(word & ((uint64_t{1} << bit) - 1)));
    if (!flags_.empty() && (flags_[e] & kRemoved)) return kNone;
    return static_cast<int32_t>(e);
}

Vec3f Lattice::displacement(size_t e) const {
    const Coord3 r = restCoord(e);
    const Vec3f p = position(e);
    return {p[0] - static_cast<float>(r[0]), p[1] - static_cast<float>(r[1]),
            p[2] - static_cast<float>(r[2])};
}

void Lattice::setPinned(size_t e, bool pinned) {
    if (e >= size()) throw ValueError("setPinned: element " + std::to_string(e) + " out of range");
    const bool was = flags_[e] & kPinned;
    if (pinned == was) return;
    if (pinned) {
        flags_[e] |= kPinned;
        pinned_.insert(std::lower_bound(pinned_.begin(), pinned_.end(), uint32_t(e)), uint32_t(e));
    } else {
        flags_[e] &= static_cast<uint8_t>(~kPinned);
        pinned_.erase(std::lower_bound(pinned_.begin(), pinned_.end(), uint32_t(e)));
    }
}

void Lattice::setPosition(size_t e, const Vec3f& p) {
    if (e >= size())
        throw ValueError("setPosition: element " + std::to_string(e) + " out of range");
    for (int c = 0; c < 3; ++c) {
        if (!std::isfinite(p[c])) throw ValueError("setPosition: position is not finite");
    }
    for (int c = 0; c < 3; ++c) positions(c)[e] = p[c];
}

void Lattice::resetPositions() {
    forEachElement([&](size_t e, const Coord3& r) {
        for (int c = 0; c < 3; ++c) positions(c)[e] = static_cast<float>(r[c]);
    });
    // At rest a link spans exactly one voxel along its axis and none across it. Half limits
    // with lo <= 0.5 <= hi stay on either side of 0.5 when onGrid moves them inward onto any
    // grid step up to 0.5 (0.5 is on all of them), so every link holds exactly on those grids.
    for (int c = 0; c < 3; ++c) {
        bool holds = true;
        for (const HalfLimits& l : halfLimitsForAxis(materials_, c)) {
            holds = holds && l.lo <= 0.5f && l.hi >= 0.5f && l.shear >= 0.0f;
        }
        exactGrid_[c] = holds ? 0.5f : 0.0f;
    }
}

bool Lattice::tear(size_t e, int d) {
    int32_t& link = nbr_[e * kDirections + d];
    if (link == kNone) return false;
    if (torn_.empty()) torn_.assign(size(), 0);
    const auto n = static_cast<size_t>(link);
    nbr_[n * kDirections + opposite(d)] = kNone;
    link = kNone;
    torn_[e] |= uint8_t(1u << d);
    torn_[n] |= uint8_t(1u << opposite(d));
    ++tornLinks_;
    return true;
}

size_t Lattice::remove(std::span<const uint32_t> elements) {
    for (const uint32_t e : elements) {
        if (e >= size()) {
            throw ValueError("remove: element " + std::to_string(e) + " out of range (" +
                             std::to_string(size()) + " elements)");
        }
    }
    size_t newly = 0;
    for (const uint32_t e : elements) {
        if (flags_[e] & kRemoved) continue;
        flags_[e] |= kRemoved;
        ++newly;
        for (int d = 0; d < kDirections; ++d) {
            int32_t& link = nbr_[size_t{e} * kDirections + d];
            if (link != kNone) {
                nbr_[static_cast<size_t>(link) * kDirections + opposite(d)] = kNone;
                link = kNone;
            }
        }
    }
    removedCount_ += newly;
    return newly;
}

double Lattice::voxelSize() const {
    const auto& m = worldFromIndex_;
    return std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
}

size_t Lattice::bytesUsed() const {
    size_t bytes = footprint(nbr_) + capacityBytes(density_) + footprint(material_) +
                   footprint(flags_) + torn_.capacity() + capacityBytes(blocks_) +
                   capacityBytes(blockWordBase_) + capacityBytes(pinned_);
    for (const auto& p : pos_) bytes += footprint(p);
    // unordered_map: one node (key, value, next pointer, cached hash) per entry plus buckets.
    bytes += blockIndex_.size() * (sizeof(uint64_t) * 2 + sizeof(void*) * 2) +
             blockIndex_.bucket_count() * sizeof(void*);
    return bytes;
}

}  // namespace vitreo::core
