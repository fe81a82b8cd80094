// Monotone priority queues for the per-axis ChainMail solve.
//
// Per axis the Enhanced ChainMail order ("largest constraint violation first", Schill et al.
// 1999) is Dijkstra's order on the difference constraints of the links, so popped keys never
// decrease (in the max-violation sense). A radix heap exploits that: it is exact (no
// out-of-order pops, so every element moves at most once) and costs O(1) amortised per
// operation plus one redistribution per distinct key bit, instead of O(log n) per operation in
// the binary tree the paper used.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

namespace vitreo::core::detail {

/// Min radix heap on 32-bit keys with a 32-bit payload. Keys pushed below the last popped key
/// (possible only through float rounding or an invalid start state) are raised to it, so they
/// are popped next.
class RadixQueue {
public:
    bool empty() const { return size_ == 0; }
    size_t size() const { return size_; }
    /// Smallest key push() accepts unchanged (the last popped key).
    uint32_t floorKey() const { return last_; }

    void push(uint32_t key, uint32_t payload) {
        key = std::max(key, last_);
        buckets_[bucketOf(key)].push_back((uint64_t{key} << 32) | payload);
        ++size_;
    }

    /// Removes and returns (key << 32) | payload with the smallest key. Equal keys come out in
    /// a fixed (LIFO) order, so the queue is deterministic.
    uint64_t pop() {
        if (buckets_[0].empty()) {
            int i = 1;
            while (buckets_[i].empty()) ++i;
            std::vector<uint64_t>& from = buckets_[i];
            last_ = static_cast<uint32_t>(*std::min_element(from.begin(), from.end()) >> 32);
            for (const uint64_t item : from) {
                buckets_[bucketOf(static_cast<uint32_t>(item >> 32))].push_back(item);
            }
            from.clear();
        }
        const uint64_t item = buckets_[0].back();
        buckets_[0].pop_back();
        --size_;
        return item;
    }

    void clear() {
        for (auto& b : buckets_) b.clear();
        last_ = 0;
        size_ = 0;
    }

    size_t bytesUsed() const {
        size_t bytes = 0;
        for (const auto& b : buckets_) bytes += b.capacity() * sizeof(uint64_t);
        return bytes;
    }

private:
    int bucketOf(uint32_t key) const {
        return key == last_ ? 0 : 32 - std::countl_zero(key ^ last_);
    }

    std::array<std::vector<uint64_t>, 33> buckets_;
    uint32_t last_ = 0;
    size_t size_ = 0;
};

/// Binary-heap queue with the same interface (the paper's approach), for comparison.
class HeapQueue {
public:
    bool empty() const { return heap_.empty(); }
    size_t size() const { return heap_.size(); }
    uint32_t floorKey() const { return 0; }
    void push(uint32_t key, uint32_t payload) { heap_.push((uint64_t{key} << 32) | payload); }
    uint64_t pop() {
        const uint64_t item = heap_.top();
        heap_.pop();
        return item;
    }
    void clear() {
        std::vector<uint64_t> storage = std::move(container());
        storage.clear();
        heap_ = decltype(heap_)(std::greater<uint64_t>(), std::move(storage));
    }
    size_t bytesUsed() const { return container().capacity() * sizeof(uint64_t); }

private:
    // std::priority_queue with access to its storage, to reuse and measure it.
    struct Heap : std::priority_queue<uint64_t, std::vector<uint64_t>, std::greater<uint64_t>> {
        using priority_queue::priority_queue;
        std::vector<uint64_t>& storage() { return c; }
        const std::vector<uint64_t>& storage() const { return c; }
    };
    std::vector<uint64_t>& container() { return heap_.storage(); }
    const std::vector<uint64_t>& container() const { return heap_.storage(); }
    Heap heap_;
};

}  // namespace vitreo::core::detail
