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

/// Min radix heap on 32-bit keys with a 32-bit payload, in base 2048. An item's bucket is
/// (level, digit): level = the highest 11-bit digit in which its key differs from the last
/// popped key, digit = that digit of the key. Level 0 buckets therefore each hold one key
/// value, and an item only ever moves to a lower level (at most twice in its life), where a
/// base-2 radix heap moves it up to 32 times: a ChainMail wave front's keys differ in about 20
/// low bits, so most items are queued at level 1 and redistributed once (base 256 would queue
/// them a level higher, and move each once more). Bit maps per level (with a word summary)
/// find the lowest non-empty bucket with two bit scans. vitreo_bench_core queue_radix
/// (tests/core/bench_core.cpp) times the queue alone on a real solve's operations.
///
/// Keys pushed below the last popped key (possible only through float rounding or an invalid
/// start state) are raised to it, so they are popped next. Each bucket is a stack of fixed-size
/// chunks drawn from one shared pool, so the memory held follows the peak number of queued
/// items (the wave front), not the sum of every bucket's own peak.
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
        used_ = other.used_;
        summary_ = other.summary_;
        free_ = other.free_;
        freeCount_ = other.freeCount_;
        last_ = other.last_;
        size_ = other.size_;
        peak_ = other.peak_;
        current_ = other.current_;
        other.pool_.clear();
        other.head_.fill(nullptr);
        for (auto& level : other.used_) level.fill(0);
        other.summary_.fill(0);
        other.free_ = nullptr;
        other.freeCount_ = 0;
        other.last_ = 0;
        other.size_ = 0;
        other.peak_ = 0;
        return *this;
    }

    bool empty() const { return size_ == 0; }
    size_t size() const { return size_; }
    /// Largest size() since the last clear().
    size_t peak() const { return peak_; }
    /// Smallest key push() accepts unchanged (the last popped key).
    uint32_t floorKey() const { return last_; }

    // push() and pop() are a few instructions on their common paths (a chunk with room, the
    // current bucket not empty) and are inlined into the solver's loop, where a call would
    // cost more than the work in register saves; chunk changes and refills are out of line.
    [[gnu::always_inline]] void push(uint32_t key, uint32_t payload) {
        key = std::max(key, last_);
        append(bucketOf(key), (uint64_t{key} << 32) | payload);
        if (++size_ > peak_) peak_ = size_;
    }

    /// Removes and returns (key << 32) | payload with the smallest key. Equal keys come out in
    /// a fixed (LIFO) order, so the queue is deterministic.
    [[gnu::always_inline]] uint64_t pop() {
        Chunk* c = head_[current_];
        if (!c || c->count <= 1) [[unlikely]]
            return popSlow();
        const uint64_t item = c->items[--c->count];
        last_ = static_cast<uint32_t>(item >> 32);
        --size_;
        return item;
    }

    // A loop with no call in it: tryPop() and pushReserved() never call out, so a solver's
    // loop over them keeps its pointers and limits in registers (a call anywhere in a loop
    // makes GCC keep them on the stack: the x86-64 ABI preserves no XMM register across one,
    // and only six general ones), which pop() and push(), with their out-of-line slow paths,
    // would cost: reloads on every neighbour visited. The loop runs
    //     for (;;) { while (q.tryPop(item)) { ... q.pushReserved(k, p); ... } q.prepare();
    //                if (q.empty()) break; }

    /// The pushes that a tryPop() returning true guarantees a chunk each: one element's visit,
    /// one per neighbour.
    static constexpr uint32_t kReservedPushes = 6;

    /// pop() when the current bucket has an item and the free list a chunk for each of the
    /// next kReservedPushes pushes; false (nothing popped) otherwise: call prepare().
    [[gnu::always_inline]] bool tryPop(uint64_t& item) {
        Chunk* c = head_[current_];
        if (!c || c->count == 0 || freeCount_ < kReservedPushes) [[unlikely]]
            return false;
        item = c->items[--c->count];
        last_ = static_cast<uint32_t>(item >> 32);
        --size_;
        return true;
    }

    /// push() that takes a new chunk from the free list, never from the allocator: only
    /// after a tryPop() that returned true, at most kReservedPushes times.
    [[gnu::always_inline]] void pushReserved(uint32_t key, uint32_t payload) {
        key = std::max(key, last_);
        const int b = bucketOf(key);
        Chunk* c = head_[b];
        if (!c || c->count == kChunkItems) [[unlikely]]
            c = takeFree(b);
        c->items[c->count++] = (uint64_t{key} << 32) | payload;
        if (++size_ > peak_) peak_ = size_;
    }

    /// Out of line, when tryPop() returned false: returns the current bucket's emptied top
    /// chunk, moves to the next non-empty bucket (unless the queue is empty) and refills the
    /// free list, so that tryPop() succeeds next, if anything is queued.
    [[gnu::noinline]] void prepare() {
        if (Chunk* c = head_[current_]; c && c->count == 0) release(current_);
        if (size_ > 0 && !head_[current_]) {
            int b = lowestBucket(0);
            if (b < 0) b = refill();
            current_ = b;
        }
        while (freeCount_ < kReservedPushes) addFree(allocate());
    }

    /// Payload of the item the pop after the next `ahead` pops returns (upcoming(0): the next
    /// pop), when it is in the same bucket, else UINT32_MAX: lets the caller prefetch its data.
    uint32_t upcoming(uint32_t ahead) const {
        const Chunk* c = head_[current_];
        if (!c || c->count <= ahead) return UINT32_MAX;
        return static_cast<uint32_t>(c->items[c->count - 1 - ahead]);
    }

    void clear() {
        for (int b = 0; b < kBuckets; ++b) {
            while (head_[b]) release(b);
        }
        last_ = 0;
        size_ = 0;
        peak_ = 0;
        current_ = 0;
    }

    size_t bytesUsed() const { return pool_.size() * sizeof(Chunk); }

private:
    static constexpr int kDigitBits = 11;  // 3 levels of 2048 buckets
    static constexpr int kDigits = 1 << kDigitBits;
    static constexpr int kWords = kDigits / 64;
    static constexpr int kLevels = (32 + kDigitBits - 1) / kDigitBits;
    static constexpr int kBuckets = kLevels * kDigits;
    static constexpr uint32_t kChunkItems = 126;  // a chunk is 1 KiB
    struct Chunk {
        Chunk* next;
        uint32_t count;
        uint64_t items[kChunkItems];
    };

    static_assert(kLevels == 3, "bucketOf compares against the level boundaries");
    [[gnu::always_inline]] int bucketOf(uint32_t key) const {
        const uint32_t diff = key ^ last_;
        const int level = diff >> (2 * kDigitBits) ? 2 : (diff >> kDigitBits ? 1 : 0);
        return level * kDigits + static_cast<int>((key >> (kDigitBits * level)) & (kDigits - 1));
    }

    /// pop() when the current bucket is empty or about to be.
    [[gnu::noinline]] uint64_t popSlow() {
        // tryPop() can leave the current bucket's top chunk empty.
        if (Chunk* c = head_[current_]; c && c->count == 0) release(current_);
        int b = head_[current_] ? current_ : lowestBucket(0);
        if (b < 0) b = refill();
        current_ = b;
        Chunk* c = head_[b];
        const uint64_t item = c->items[--c->count];
        if (c->count == 0) release(b);
        last_ = static_cast<uint32_t>(item >> 32);
        --size_;
        return item;
    }

    /// Lowest non-empty bucket of a level, or -1.
    int lowestBucket(int level) const {
        const uint32_t words = summary_[level];
        if (!words) return -1;
        const int w = std::countr_zero(words);
        return level * kDigits + w * 64 + std::countr_zero(used_[level][w]);
    }

    void markUsed(int b) {
        const int level = b / kDigits, digit = b % kDigits;
        used_[level][digit >> 6] |= uint64_t{1} << (digit & 63);
        summary_[level] |= uint32_t{1} << (digit >> 6);
    }
    void markEmpty(int b) {
        const int level = b / kDigits, digit = b % kDigits;
        used_[level][digit >> 6] &= ~(uint64_t{1} << (digit & 63));
        if (!used_[level][digit >> 6]) summary_[level] &= ~(uint32_t{1} << (digit >> 6));
    }

    [[gnu::always_inline]] void append(int b, uint64_t item) {
        Chunk* c = head_[b];
        if (!c || c->count == kChunkItems) [[unlikely]]
            c = grow(b);
        c->items[c->count++] = item;
    }

    /// Puts a fresh chunk on top of bucket b (full or empty) and returns it.
    [[gnu::noinline]] Chunk* grow(int b) {
        if (!free_) addFree(allocate());
        return takeFree(b);
    }

    /// A new chunk, owned by the pool.
    Chunk* allocate() {
        pool_.push_back(std::make_unique<Chunk>());
        return pool_.back().get();
    }

    /// Puts chunk c on the free list.
    void addFree(Chunk* c) {
        c->next = free_;
        free_ = c;
        ++freeCount_;
    }

    /// grow() from the free list, which must not be empty.
    [[gnu::always_inline]] Chunk* takeFree(int b) {
        Chunk* fresh = free_;
        free_ = fresh->next;
        --freeCount_;
        fresh->next = head_[b];
        fresh->count = 0;
        if (!fresh->next) markUsed(b);
        head_[b] = fresh;
        return fresh;
    }

    /// Returns bucket b's top chunk to the free list.
    void release(int b) {
        Chunk* c = head_[b];
        head_[b] = c->next;
        addFree(c);
        if (!head_[b]) markEmpty(b);
    }

    /// Level 0 is empty: the smallest key of the lowest non-empty bucket becomes the new last
    /// key, and that bucket's items (which share every byte above and at its level with it)
    /// spread into lower levels. Returns the level-0 bucket that now holds the smallest key.
    int refill() {
        int b = -1;
        for (int level = 1; b < 0; ++level) b = lowestBucket(level);
        uint32_t least = UINT32_MAX, most = 0;
        for (const Chunk* c = head_[b]; c; c = c->next) {
            for (uint32_t k = 0; k < c->count; ++k) {
                const uint32_t key = static_cast<uint32_t>(c->items[k] >> 32);
                least = std::min(least, key);
                most = std::max(most, key);
            }
        }
        last_ = least;
        if (least == most) {
            // One key (a wave front crossing homogeneous material): the whole chain becomes
            // that key's level-0 bucket as it is, in the order redistribution would give.
            const int to = bucketOf(least);
            head_[to] = head_[b];
            head_[b] = nullptr;
            markEmpty(b);
            markUsed(to);
            return to;
        }
        // Detach the chain and reverse it, so the oldest chunk goes first and items keep their
        // push order: the pop order then sweeps memory in long runs.
        Chunk* chain = nullptr;
        for (Chunk* c = head_[b]; c;) {
            Chunk* next = c->next;
            c->next = chain;
            chain = c;
            c = next;
        }
        head_[b] = nullptr;
        markEmpty(b);
        // From level 1 (nearly every refill) every item goes to level 0, where its bucket is
        // its key's low digit: no level to compute.
        const bool toLevel0 = b < 2 * kDigits;
        while (chain) {
            Chunk* c = chain;
            chain = c->next;
            if (toLevel0) {
                for (uint32_t k = 0; k < c->count; ++k) {
                    append(static_cast<int>((c->items[k] >> 32) & (kDigits - 1)), c->items[k]);
                }
            } else {
                for (uint32_t k = 0; k < c->count; ++k) {
                    append(bucketOf(static_cast<uint32_t>(c->items[k] >> 32)), c->items[k]);
                }
            }
            addFree(c);
        }
        return lowestBucket(0);
    }

    std::vector<std::unique_ptr<Chunk>> pool_;  // owns every chunk
    std::array<Chunk*, kBuckets> head_{};
    std::array<std::array<uint64_t, kWords>, kLevels> used_{};  // non-empty buckets, per level
    std::array<uint32_t, kLevels> summary_{};  // per level: the words of used_ not zero
    Chunk* free_ = nullptr;
    uint32_t freeCount_ = 0;  // chunks on the free list
    uint32_t last_ = 0;
    size_t size_ = 0, peak_ = 0;
    int current_ = 0;  // the level-0 bucket popped last (the lowest while it is non-empty)
};

/// Binary-heap queue with the same interface (the paper's approach), for comparison.
class HeapQueue {
public:
    bool empty() const { return heap_.empty(); }
    size_t size() const { return heap_.size(); }
    uint32_t upcoming(uint32_t) const { return UINT32_MAX; }  // not known without popping
    size_t peak() const { return peak_; }
    /// std::priority_queue::push, inlined into the solver's loop like RadixQueue::push
    /// whatever the size of the unit that holds the loop (a call there costs the loop its
    /// registers: see RadixQueue).
    [[gnu::always_inline]] void push(uint32_t key, uint32_t payload) {
        std::vector<uint64_t>& c = container();
        c.push_back((uint64_t{key} << 32) | payload);
        std::push_heap(c.begin(), c.end(), std::greater<uint64_t>());
        peak_ = std::max(peak_, c.size());
    }
    uint64_t pop() {
        const uint64_t item = heap_.top();
        heap_.pop();
        return item;
    }
    void clear() {
        std::vector<uint64_t> storage = std::move(container());
        storage.clear();
        heap_ = decltype(heap_)(std::greater<uint64_t>(), std::move(storage));
        peak_ = 0;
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
    size_t peak_ = 0;
};

/// A queue that records every operation on the way to another one (a push as
/// key << 32 | payload, a pop as UINT64_MAX): the operation sequence of a real solve, to time
/// the queues alone by replaying it.
template <class Queue>
class TracingQueue {
public:
    TracingQueue(Queue& queue, std::vector<uint64_t>& trace) : queue_(queue), trace_(trace) {}
    bool empty() const { return queue_.empty(); }
    size_t size() const { return queue_.size(); }
    size_t peak() const { return queue_.peak(); }
    uint32_t upcoming(uint32_t ahead) const { return queue_.upcoming(ahead); }
    void push(uint32_t key, uint32_t payload) {
        trace_.push_back((uint64_t{key} << 32) | payload);
        queue_.push(key, payload);
    }
    uint64_t pop() {
        trace_.push_back(UINT64_MAX);
        return queue_.pop();
    }
    void clear() { queue_.clear(); }

private:
    Queue& queue_;
    std::vector<uint64_t>& trace_;
};

}  // namespace vitreo::core::detail
