// The element lattice of ChainMail: one element per active voxel, linked to its face
// neighbours (6 in 3D; a one-voxel-thick grid is the paper's 2D case with 4). Stored as
// structure-of-arrays so the per-axis solver kernels read plain arrays; memory is proportional
// to the active voxels (a leaf-block map replaces a dense ijk -> index table).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/LargePages.h"
#include "core/Material.h"
#include "core/Types.h"

namespace vitreo::core {

/// Neighbour slots: direction d links along axis d / 2, towards +axis when d is even.
enum Direction : int { kPosX = 0, kNegX = 1, kPosY = 2, kNegY = 3, kPosZ = 4, kNegZ = 5 };
inline constexpr int kDirections = 6;
inline constexpr int opposite(int d) {
    return d ^ 1;
}
inline constexpr int axisOf(int d) {
    return d >> 1;
}

/// Element flags.
enum ElementFlag : uint8_t { kRemoved = 1, kPinned = 2 };

/// How a voxel value (density or gray) selects a ramp material.
enum class ValueMeaning {
    Softness,   ///< value 0 rigid, 1 soft: a gray image, black rigid / white soft (paper Fig. 6)
    Stiffness,  ///< value 1 rigid, 0 soft: a density, denser is stiffer
};

/// An 8x8x8 block of active voxels (same layout as an OpenVDB leaf: bit
/// (i&7)*64 + (j&7)*8 + (k&7) of `mask`, word i&7). Elements are numbered block by block, bit
/// order inside a block, which keeps 3D neighbours close in memory.
struct VoxelBlock {
    Coord3 origin{};                 ///< multiple of 8 on every axis
    std::array<uint64_t, 8> mask{};  ///< active voxels
};

class Lattice {
public:
    static constexpr int32_t kNone = -1;
    /// Element indices are int32_t in the neighbour table (-1: no link) and 32-bit payloads in
    /// the solver queues; 2^29 elements is about 30 GiB of lattice and solver state.
    static constexpr size_t kMaxElements = size_t{1} << 29;

    Lattice() = default;

    /// Builds a lattice from active-voxel blocks and, in element order (block order, bit order
    /// inside a block), each element's density and material index into `materials`.
    /// `worldFromIndex` is a 4x4 affine matrix in OpenVDB's row-vector convention
    /// (world = [i j k 1] * M). Throws ValueError (nothing built) on empty input, a count
    /// mismatch, a misaligned or duplicate block, a NaN density or an unknown material.
    static Lattice fromBlocks(std::vector<VoxelBlock> blocks, std::vector<float> density,
                              std::vector<uint16_t> material, MaterialTable materials,
                              const std::array<double, 16>& worldFromIndex);

    /// The paper's 2D system: a width x height gray image (row-major, values in [0, 1]) becomes
    /// a one-voxel-thick lattice, pixel (x, y) at voxel (x, y, 0), material from the ramp of
    /// `materials` (gray read as `meaning`), density = gray value. Unit voxel size.
    static Lattice fromImage(std::span<const float> gray, int width, int height,
                             MaterialTable materials,
                             ValueMeaning meaning = ValueMeaning::Softness);

    size_t size() const { return flags_.size(); }  ///< elements, including removed ones
    size_t activeCount() const { return size() - removedCount_; }
    bool empty() const { return size() == 0; }

    /// Rest voxel of element e (found through the block map: O(log blocks); use
    /// forEachElement to visit all elements in order).
    Coord3 restCoord(size_t e) const;
    /// Calls fn(element, restCoord) for every element, in element order.
    template <class Fn>
    void forEachElement(Fn&& fn) const {
        for (size_t b = 0; b < blocks_.size(); ++b) forEachInBlock(b, fn);
    }
    template <class Fn>
    void forEachInBlock(size_t b, Fn&& fn) const {
        const Coord3& o = blocks_[b].origin;
        for (int w = 0; w < 8; ++w) {
            uint32_t e = blockWordBase_[b][w];
            for (uint64_t m = blocks_[b].mask[w]; m; m &= m - 1, ++e) {
                const int bit = __builtin_ctzll(m);
                fn(size_t{e}, Coord3{o[0] + w, o[1] + (bit >> 3), o[2] + (bit & 7)});
            }
        }
    }
    Vec3f position(size_t e) const { return {positions(0)[e], positions(1)[e], positions(2)[e]}; }
    Vec3f displacement(size_t e) const;
    int32_t neighbour(size_t e, int dir) const { return nbr_[e * kDirections + dir]; }
    uint16_t materialIndex(size_t e) const { return materialIndices()[e]; }
    float density(size_t e) const { return density_[e]; }
    bool removed(size_t e) const { return flags_[e] & kRemoved; }
    bool pinned(size_t e) const { return flags_[e] & kPinned; }

    /// Element at rest coordinate ijk, or kNone (also for removed elements).
    int32_t find(const Coord3& ijk) const;
    /// Index into blocks() of the block holding voxel ijk, or kNone.
    int32_t blockAt(const Coord3& ijk) const;

    /// Pinned elements never move in a solve or a relaxation.
    void setPinned(size_t e, bool pinned);
    /// The pinned elements, ascending (the solver marks them once per solve instead of
    /// testing a flag per visited neighbour).
    std::span<const uint32_t> pinnedElements() const { return pinned_; }
    /// Moves element e (no constraint checks): for tests and scene set-up.
    void setPosition(size_t e, const Vec3f& p);
    /// All elements back to their rest coordinates.
    void resetPositions();

    /// What the solver knows of axis `axis`: a power of two g such that every position on that
    /// axis is a multiple of g and every link holds its limits moved onto g (onGrid in
    /// ChainMail.h) exactly, without tolerance; 0 when that is not known. A solve on a grid
    /// step s <= g starts from such a state, which lets it skip neighbours that have already
    /// moved (see AxisProblem::exactStart). Set by resetPositions() (0.5 when every material
    /// holds the rest spacing, 0 otherwise) and by a solve; any write access to the positions
    /// (the non-const positions(), setPosition, relaxation) clears it.
    float exactGrid(int axis) const { return exactGrid_[axis]; }
    void setExactGrid(int axis, float step) { exactGrid_[axis] = step; }

    /// Removes elements (cutting / carving): their links vanish on both sides. Throws
    /// ValueError before changing anything if an index is out of range. Returns how many
    /// elements were newly removed.
    size_t remove(std::span<const uint32_t> elements);

    /// Tears the link of element e in direction d (both sides): the solver and the relaxation
    /// ignore it from then on, and both elements record it in their torn masks. Returns false
    /// (nothing changed) when there is no such link. No range check: e < size(), d < 6.
    bool tear(size_t e, int d);
    /// Element e's torn links, bit d for direction d (see Direction); kept after e is removed.
    uint8_t tornMask(size_t e) const { return torn_.empty() ? 0 : torn_[e]; }
    /// Links torn so far (each link once).
    size_t tornLinks() const { return tornLinks_; }

    const MaterialTable& materials() const { return materials_; }
    const std::array<double, 16>& worldFromIndex() const { return worldFromIndex_; }
    /// Uniform voxel edge length in world units (length of the transform's first row).
    double voxelSize() const;

    /// Bytes held by the lattice (element arrays, neighbour table, block map).
    size_t bytesUsed() const;

    // Raw arrays for the solver kernels. The positions and material indices have one more
    // element before element 0: index -1, a missing neighbour's, reads a NaN position and
    // material 0, so a solve's neighbour visit needs no test for it (a NaN violates nothing).
    const int32_t* neighbours() const { return nbr_.data(); }
    /// Write access: forgets exactGrid(axis), since the caller may move elements.
    float* positions(int axis) {
        exactGrid_[axis] = 0.0f;
        return pos_[axis].data() + 1;
    }
    const float* positions(int axis) const { return pos_[axis].data() + 1; }
    const uint16_t* materialIndices() const { return material_.data() + 1; }
    const uint8_t* flags() const { return flags_.data(); }
    const std::vector<VoxelBlock>& blocks() const { return blocks_; }

private:
    static uint64_t blockKey(const Coord3& ijk);
    void buildNeighbours();

    // The arrays a solve reads element by element (see LargePages.h).
    std::array<LargeVector<float>, 3> pos_;  // element e at e + 1, NaN at 0
    std::array<float, 3> exactGrid_{};       // see exactGrid()
    LargeVector<int32_t> nbr_;               // 6 per element
    std::vector<float> density_;
    LargeVector<uint16_t> material_;  // element e at e + 1, 0 at 0
    LargeVector<uint8_t> flags_;
    std::vector<uint32_t> pinned_;  // sorted; the elements with kPinned
    size_t removedCount_ = 0;
    std::vector<uint8_t> torn_;  // per element, bit per direction; empty until the first tear
    size_t tornLinks_ = 0;

    std::vector<VoxelBlock> blocks_;
    std::vector<std::array<uint32_t, 8>> blockWordBase_;  // first element of each mask word
    std::unordered_map<uint64_t, uint32_t> blockIndex_;
    MaterialTable materials_;
    std::array<double, 16> worldFromIndex_{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

}  // namespace vitreo::core
