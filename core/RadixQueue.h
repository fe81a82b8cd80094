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
#include <memory>
#include <queue>
#include <vector>

namespace vitreo::core::detail {

/// Min radix heap on 32-bit keys with a 32-bit payload. Keys pushed below the last popped key
/// (possible only through float rounding or an invalid start state) are raised to it, so they
/// are popped next. Each of the 33 buckets is a stack of fixed-size chunks drawn from one
/// shared pool, so the memory held follows the peak number of queued items (the wave front),
/// not the sum of every bucket's own peak as separate vectors would.
class RadixQueue {
public:
    RadixQueue() { head_.fill(nullptr); }
    // The queue is empty between solves, so a copy starts empty (a solver holding one stays
    // copyable); moves keep the chunks, whose addresses the unique_ptrs keep stable.
    RadixQueue(const RadixQueue&) : RadixQueue() {}
    RadixQueue& operator=(const RadixQueue& other) {
        if (this != &other) clear();
        return *this;
    }
    RadixQueue(RadixQueue&& other) noexcept { *this = std::move(other); }
    RadixQueue& operator=(RadixQueue&& other) noexcept {
        if (this == &other) return *this;
        pool_ = std::move(other.pool_);
        head_ = other.head_;
        free_ = other.free_;
        last_ = other.last_;
        size_ = other.size_;
        other.pool_.clear();
        other.head_.fill(nullptr);
        other.free_ = nullptr;
        other.last_ = 0;
        other.size_ = 0;
        return *this;
    }

    bool empty() const { return size_ == 0; }
    size_t size() const { return size_; }
    /// Smallest key push() accepts unchanged (the last popped key).
    uint32_t floorKey() const { return last_; }

    void push(uint32_t key, uint32_t payload) {
        key = std::max(key, last_);
        append(bucketOf(key), (uint64_t{key} << 32) | payload);
        ++size_;
    }

    /// Removes and returns (key << 32) | payload with the smallest key. Equal keys come out in
    /// a fixed (LIFO) order, so the queue is deterministic.
    uint64_t pop() {
        if (!head_[0]) refill();
        Chunk* c = head_[0];
        const uint64_t item = c->items[--c->count];
        if (c->count == 0) release(0);
        --size_;
        return item;
    }

    void clear() {
        for (int b = 0; b < kBuckets; ++b) {
            while (head_[b]) release(b);
        }
        last_ = 0;
        size_ = 0;
    }

    size_t bytesUsed() const { return pool_.size() * sizeof(Chunk); }

private:
    static constexpr int kBuckets = 33;
    static constexpr uint32_t kChunkItems = 255;
    struct Chunk {
        Chunk* next;
        uint32_t count;
        uint64_t items[kChunkItems];
    };

    int bucketOf(uint32_t key) const {
        return key == last_ ? 0 : 32 - std::countl_zero(key ^ last_);
    }

    void append(int b, uint64_t item) {
        Chunk* c = head_[b];
        if (!c || c->count == kChunkItems) {
            Chunk* fresh = free_;
            if (fresh) {
                free_ = fresh->next;
            } else {
                pool_.push_back(std::make_unique<Chunk>());
                fresh = pool_.back().get();
            }
            fresh->next = c;
            fresh->count = 0;
            head_[b] = c = fresh;
        }
        c->items[c->count++] = item;
    }

    /// Returns bucket b's top chunk to the free list.
    void release(int b) {
        Chunk* c = head_[b];
        head_[b] = c->next;
        c->next = free_;
        free_ = c;
    }

    /// Bucket 0 is empty: the smallest key of the first non-empty bucket becomes the new last
    /// key and that bucket's items spread into lower buckets (each item only ever moves down,
    /// at most 32 times in its life: the radix heap's amortised bound).
    void refill() {
        int i = 1;
        while (!head_[i]) ++i;
        uint64_t least = UINT64_MAX;
        for (const Chunk* c = head_[i]; c; c = c->next) {
            for (uint32_t k = 0; k < c->count; ++k) least = std::min(least, c->items[k]);
        }
        last_ = static_cast<uint32_t>(least >> 32);
        // Oldest chunk first, so items keep their push order (as one vector per bucket would):
        // the pop order then sweeps memory in long runs.
        chain_.clear();
        for (Chunk* c = head_[i]; c; c = c->next) chain_.push_back(c);
        head_[i] = nullptr;
        for (auto it = chain_.rbegin(); it != chain_.rend(); ++it) {
            Chunk* c = *it;
            for (uint32_t k = 0; k < c->count; ++k) {
                append(bucketOf(static_cast<uint32_t>(c->items[k] >> 32)), c->items[k]);
            }
            c->next = free_;
            free_ = c;
        }
    }

    std::vector<std::unique_ptr<Chunk>> pool_;  // owns every chunk
    std::array<Chunk*, kBuckets> head_{};
    Chunk* free_ = nullptr;
    std::vector<Chunk*> chain_;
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
