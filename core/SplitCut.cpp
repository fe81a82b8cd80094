// Where a split solve (core/SplitSolve.cpp) cuts the lattice: the axis with the most to do,
// a plane across it through the sponsors' median, each element's owner byte
// (core/impl/SolveState.h); and how the cut follows the halves' timings from solve to solve.
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/ChainMail.h"
#include "core/Hash.h"
#include "core/impl/SolveState.h"
#include "core/impl/SplitCut.h"

namespace vitreo::core {

using namespace impl;

int ChainMailSolver::splitAxis(const Lattice& lattice, std::span<const uint32_t> ids,
                               const std::array<std::vector<float>, 3>& targets) {
    if (options_.order != Order::Enhanced || lattice.size() < options_.splitMinElements ||
        ids.empty()) {
        return -1;
    }
    const size_t threads = std::min<size_t>(
        tbb::this_task_arena::max_concurrency(),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    if (threads < 2 || threads > 3) return -1;  // from four threads on, each axis has its own
    // The axis with the largest total sponsor displacement has the most to do.
    std::array<double, 3> moved{};
    for (int c = 0; c < 3; ++c) {
        const float* x = lattice.positions(c);
        for (size_t i = 0; i < ids.size(); ++i) moved[c] += std::fabs(targets[c][i] - x[ids[i]]);
    }
    const int axis = int(std::max_element(moved.begin(), moved.end()) - moved.begin());
    if (moved[axis] == 0) return -1;
    // Only a solve whose moves all go one way is independent of order (see offer in
    // core/impl/AxisVisit.h).
    bool up = false, down = false;
    const float* x = lattice.positions(axis);
    for (size_t i = 0; i < ids.size(); ++i) {
        up |= targets[axis][i] > x[ids[i]];
        down |= targets[axis][i] < x[ids[i]];
    }
    if (up == down) return -1;
    splitUp_ = up;

    // The cut: a plane through the sponsors' median, across the direction in which they
    // spread most (a grabbed face splits into two half faces whose waves run side by side);
    // for a compact sponsor set, across the lattice's longest extent. Whole 8^3 blocks go to
    // one half or the other.
    std::array<std::vector<float>, 3> coords;
    int across = 0;
    float spread = -1;
    for (int c = 0; c < 3; ++c) {
        const float* x = lattice.positions(c);
        coords[c].resize(ids.size());
        for (size_t i = 0; i < ids.size(); ++i) coords[c][i] = x[ids[i]];
        const auto [lo, hi] = std::minmax_element(coords[c].begin(), coords[c].end());
        if (*hi - *lo > spread) spread = *hi - *lo, across = c;
    }
    // The blocks' extent: lo = the lowest origin, hi = the highest origin + 8.
    std::array<int, 3> lo{INT32_MAX, INT32_MAX, INT32_MAX}, hi{INT32_MIN, INT32_MIN, INT32_MIN};
    for (const VoxelBlock& b : lattice.blocks()) {
        for (int c = 0; c < 3; ++c)
            lo[c] = std::min(lo[c], b.origin[c]), hi[c] = std::max(hi[c], b.origin[c] + 8);
    }
    if (spread < 8) {
        for (int c = 0; c < 3; ++c) {
            if (hi[c] - lo[c] > hi[across] - lo[across]) across = c;
        }
    }
    std::vector<float>& along = coords[across];
    std::nth_element(along.begin(), along.begin() + along.size() / 2, along.end());
    const int median = int(std::lround(along[along.size() / 2] / 8.0f)) * 8;

    // The owner bytes follow from the rest coordinates alone (face links join rest neighbours),
    // so they are kept while the blocks, the axis and the cut stay. An edge bit must never be
    // missing (an interior visit would write the other half's elements), hence the blocks'
    // fingerprint in the key and not just the lattice's size.
    uint64_t blocksHash = kFnv1aOffset;
    // FNV-1a over whole words: the blocks' identity, not their bytes, is what must match.
    auto mix = [&blocksHash](uint64_t v) { blocksHash = (blocksHash ^ v) * kFnv1aPrime; };
    for (const VoxelBlock& b : lattice.blocks()) {
        for (int c = 0; c < 3; ++c) mix(uint32_t(b.origin[c]));
        for (const uint64_t word : b.mask) mix(word);
    }
    // The cut: the median shifted by the layers the last splits' timings moved it (see
    // cutShiftWanted), each half keeping a layer of blocks.
    const std::array<int64_t, 4> key{int64_t(lattice.size()), across, median, int64_t(blocksHash)};
    if (key != ownerKey_ || owner_.size() != lattice.size()) {
        ownerKey_ = key;
        splitShift_ = 0;
        splitLean_ = 0;
        ownerCut_ = INT32_MIN;  // every block to be computed
    }
    int cut = median + 8 * splitShift_;
    if (hi[across] - lo[across] >= 16) cut = std::clamp(cut, lo[across] + 8, hi[across] - 8);
    splitShift_ = (cut - median) / 8;
    splitLayers_ = {(cut - lo[across]) / 8, (hi[across] - cut) / 8};
    if (cut != ownerCut_) {
        // Only the blocks next to the old or the new cut change.
        const bool all = ownerCut_ == INT32_MIN;
        if (all) owner_.assign(lattice.size(), 0);
        const int from = all ? INT32_MIN : std::min(cut, ownerCut_) - 8;
        const int to = all ? INT32_MAX : std::max(cut, ownerCut_);
        const std::vector<VoxelBlock>& blocks = lattice.blocks();
        for (size_t b = 0; b < blocks.size(); ++b) {
            const int o = blocks[b].origin[across];
            if (o < from || o > to) continue;
            lattice.forEachInBlock(b, [&](size_t e, const Coord3& ijk) {
                const int c = ijk[across];
                owner_[e] = (c >= cut ? kHalfBit : 0) | (c == cut - 1 || c == cut ? kEdgeBit : 0);
            });
        }
        ownerCut_ = cut;
    }
    return axis;
}

namespace impl {

int cutShiftWanted(const std::array<double, 2>& busy, const std::array<int, 2>& layers) {
    // A layer costs about its half's busy time over the half's layers. Moving one narrows the
    // gap only when the gap is larger than that layer's cost; otherwise the cut would swing
    // back and forth.
    const double gap = busy[0] - busy[1];
    if (layers[0] > 1 && gap > busy[0] / layers[0]) return -1;
    if (layers[1] > 1 && -gap > busy[1] / layers[1]) return 1;
    return 0;
}

}  // namespace impl

}  // namespace vitreo::core
