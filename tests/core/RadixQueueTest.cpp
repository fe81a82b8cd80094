// The monotone radix heap pops keys in order, like a binary heap.
#include "core/RadixQueue.h"

#include <gtest/gtest.h>

#include <random>

namespace vitreo::core::detail {
namespace {

TEST(RadixQueue, PopsInKeyOrderUnderMonotonePushes) {
    std::mt19937 rng(3);
    RadixQueue radix;
    HeapQueue heap;
    uint32_t payload = 0;
    for (int round = 0; round < 3; ++round) {  // reuse after clear()
        radix.clear();
        heap.clear();
        for (int i = 0; i < 2000; ++i) {
            const uint32_t key = rng() % 100000;
            radix.push(key, payload);
            heap.push(key, payload++);
        }
        uint32_t last = 0;
        size_t popped = 0;
        while (!radix.empty()) {
            const uint64_t r = radix.pop();
            const uint64_t h = heap.pop();
            const uint32_t key = static_cast<uint32_t>(r >> 32);
            ASSERT_EQ(key, static_cast<uint32_t>(h >> 32));  // same key sequence
            ASSERT_GE(key, last);
            last = key;
            ++popped;
            // Dijkstra-like: new keys are never below the last popped one.
            if (popped % 3 == 0 && popped < 6000) {
                const uint32_t k = last + rng() % 5000;
                radix.push(k, payload);
                heap.push(k, payload++);
            }
        }
        EXPECT_TRUE(heap.empty());
        EXPECT_GT(popped, 2000u);
    }
    EXPECT_GT(radix.bytesUsed(), 0u);
}

// The call-free loop's interface (tryPop, pushReserved, prepare) gives the heap's key order
// too, with up to kReservedPushes pushes after each pop, chunks starting and running out
// inside the loop, and pop() and push() used on the same queue in between.
TEST(RadixQueue, CallFreeLoopPopsInKeyOrder) {
    std::mt19937 rng(11);
    RadixQueue radix;
    HeapQueue heap;
    uint32_t payload = 0;
    for (int round = 0; round < 3; ++round) {
        radix.clear();
        heap.clear();
        for (int i = 0; i < 3000; ++i) {
            const uint32_t key = rng() % 200000;
            radix.push(key, payload);
            heap.push(key, payload++);
        }
        uint32_t last = 0;
        size_t popped = 0, prepares = 0;
        auto check = [&](uint64_t r) {
            const uint64_t h = heap.pop();
            const auto key = static_cast<uint32_t>(r >> 32);
            ASSERT_EQ(key, static_cast<uint32_t>(h >> 32));
            ASSERT_GE(key, last);
            last = key;
            ++popped;
        };
        for (;;) {
            uint64_t r;
            while (radix.tryPop(r)) {
                check(r);
                if (popped < 20000) {
                    // Up to the reserved pushes, many of them at the popped key (the current
                    // bucket) or just above it.
                    const uint32_t pushes = rng() % (RadixQueue::kReservedPushes + 1);
                    for (uint32_t i = 0; i < pushes; ++i) {
                        const uint32_t k = last + (rng() % 2 ? 0 : rng() % 3000);
                        radix.pushReserved(k, payload);
                        heap.push(k, payload++);
                    }
                }
                if (popped % 997 == 0 && !radix.empty()) {
                    check(radix.pop());
                    radix.push(last + 7, payload);
                    heap.push(last + 7, payload++);
                }
            }
            radix.prepare();
            ++prepares;
            if (radix.empty()) break;
        }
        EXPECT_TRUE(heap.empty());
        EXPECT_GT(popped, 20000u);
        EXPECT_GT(prepares, 10u);
    }
}

// A wave front of about 2000 items moving through a million keys: the chunks in use follow the
// front (a few per non-empty bucket), not the million items that passed through.
TEST(RadixQueue, MemoryFollowsTheWaveFrontNotTheTotal) {
    std::mt19937 rng(5);
    RadixQueue q;
    auto run = [&](size_t operations) {
        q.clear();
        uint32_t payload = 0;
        for (int i = 0; i < 2000; ++i) q.push(rng() % 5000, payload++);
        for (size_t i = 0; i < operations; ++i) {
            const uint32_t key = static_cast<uint32_t>(q.pop() >> 32);
            q.push(key + rng() % 5000, payload++);
        }
        return q.bytesUsed();
    };
    const size_t million = run(1000000);
    EXPECT_LT(million, 1000000u * sizeof(uint64_t) / 4);  // a quarter of the items' bytes
    const size_t twoMillion = run(2000000);
    EXPECT_LE(twoMillion, million + million / 4);  // does not grow with the total
}

// upcoming(k) names the item that the pop after the next k pops returns (upcoming(0): the next
// one), which the solver prefetches, or says it does not know.
TEST(RadixQueue, UpcomingNamesALaterPop) {
    RadixQueue q;
    for (uint32_t i = 0; i < 600; ++i) q.push(1000 + i % 3, i);  // three keys, 200 each
    std::vector<uint32_t> predicted, popped;
    size_t known = 0;
    while (!q.empty()) {
        const uint32_t next = q.upcoming(4);
        predicted.push_back(next);
        known += next != UINT32_MAX;
        popped.push_back(static_cast<uint32_t>(q.pop()));
    }
    for (size_t i = 0; i + 4 < popped.size(); ++i) {
        if (predicted[i] != UINT32_MAX) {
            EXPECT_EQ(predicted[i], popped[i + 4]) << i;
        }
    }
    EXPECT_GT(known, 500u);  // known almost always inside a bucket
}

TEST(RadixQueue, KeysBelowTheFloorAreRaised) {
    RadixQueue q;
    q.push(10, 1);
    q.push(20, 2);
    EXPECT_EQ(static_cast<uint32_t>(q.pop()), 1u);
    EXPECT_EQ(q.floorKey(), 10u);
    q.push(5, 3);  // below the floor: comes out next, with key 10
    const uint64_t item = q.pop();
    EXPECT_EQ(item >> 32, 10u);
    EXPECT_EQ(static_cast<uint32_t>(item), 3u);
    EXPECT_EQ(static_cast<uint32_t>(q.pop()), 2u);
    EXPECT_TRUE(q.empty());
}

}  // namespace
}  // namespace vitreo::core::detail

namespace vitreo::core::detail {
namespace {

TEST(RadixQueue, CopiesStartEmptyMovesKeepItems) {
    RadixQueue q;
    q.push(7, 1);
    RadixQueue copy(q);
    EXPECT_TRUE(copy.empty());
    RadixQueue moved(std::move(q));
    ASSERT_EQ(moved.size(), 1u);
    EXPECT_EQ(static_cast<uint32_t>(moved.pop()), 1u);
    EXPECT_TRUE(q.empty());  // moved-from: empty and usable
    q.push(3, 4);
    EXPECT_EQ(static_cast<uint32_t>(q.pop()), 4u);
}

}  // namespace
}  // namespace vitreo::core::detail
