// One axis of a solve on two threads (ChainMailSolver, SolveOptions::parallelAxes).
//
// The lattice is cut by a plane into two halves (core/SplitCut.cpp), each with its own queue
// and stepped by one thread at a time (see SplitTeam); an offer to an element of the other
// half travels as a message through a ring. The halves never synchronise on keys: since a
// solve whose moves all go one way ends at the same fixed point whatever order it meets the
// offers in (see offer in core/impl/AxisVisit.h), the result is the single-threaded one bit
// for bit. Order only costs work: an offer that arrives after its element moved moves it
// again (counted in maxMovesPerElement), so a half that runs far ahead of the other waits for
// it (kLead), a hint that needs no handshake. A solve with moves both ways (sponsors pulling
// apart, or a start state with violated links next to a sponsor) is not monotone, and is left
// to one thread.
//
// Only one axis is split: the pacing couples the halves, so a split runs at the pace of the
// slower core while it lasts. Splitting all three axes, their halves stepped in turn by each
// thread, gains less than one split beside two whole axes (vitreo_bench_core
// enhanced_3axis_parallel, tests/core/bench_core.cpp).
#include "core/impl/SplitSolve.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "core/ChainMail.h"
#include "core/KernelTarget.h"
#include "core/RadixQueue.h"
#include "core/impl/AxisVisit.h"
#include "core/impl/SolveState.h"

namespace vitreo::core::impl {

namespace {

struct SplitMessage {
    uint32_t item;  ///< the element, as queued
    float bound;
};

struct SplitShared {
    static constexpr uint64_t kRing = uint64_t{1} << 14;  // messages in flight per direction
    /// One half's counters, on a cache line of their own (aligned through the first).
    struct Side {
        alignas(64) std::atomic<uint64_t> sent{0};  ///< messages sent to the other half
        std::atomic<uint64_t> published{0};  ///< (idle << 63) | messages drained from the other
        std::atomic<uint32_t> clock{0};      ///< the last key popped (a hint, see kLead)
    };
    /// How far (in keys) a half may run ahead of the other. Offers come late only to a half
    /// that is ahead; each such offer moves an element again and its wave behind it, so a half
    /// that gets far ahead (the other thread descheduled by the operating system) mostly makes
    /// work. 2^16 keys are 1/128 of a violation (a float's 23 bits of mantissa), about one layer of
    /// a wave.
    static constexpr uint32_t kLead = uint32_t{1} << 16;
    std::array<Side, 2> side;
    std::array<std::unique_ptr<SplitMessage[]>, 2> outbox;  // rings, written by their side
    std::atomic<bool> failed{false};  ///< a half threw: the other stops waiting for it
};

inline void cpuRelax(uint32_t& spins) {
    if (++spins < 256) {
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
    } else {
        std::this_thread::yield();  // the other half may be waiting for this core
    }
}

/// A batch's offers to the other half of a split solve, sent after the batch.
struct SplitOutgoing {
    static constexpr bool kSplit = true;
    static constexpr bool kSharedPages = true;
    static constexpr int kBatch = 64;  ///< pops per batch
    explicit SplitOutgoing(uint8_t half) : me(half) {}
    const uint8_t me;
    uint32_t count = 0;
    // Up to one per neighbour of each pop; left uninitialised: `count` says what it holds.
    std::array<SplitMessage, kBatch * kDirections> messages;
    [[gnu::always_inline]] void send(uint32_t item, float bound) {
        messages[count++] = {item, bound};
    }
};

/// One half of a split solve: moves only `Up` (or only down). Aligned (through its first
/// member) so that the two halves' counters, written on every push, never share a cache line.
template <int Axis, bool Up>
class SplitHalf {
public:
    static constexpr bool kSplit = true;
    static constexpr bool kSharedPages = true;
    static constexpr uint64_t kIdle = uint64_t{1} << 63;
    static constexpr int kBatch = SplitOutgoing::kBatch;
    SplitHalf(SplitShared& shared, int me, const AxisArrays& a, detail::RadixQueue& queue)
        : me(uint8_t(me)),
          shared_(shared),
          mine_(shared.side[me]),
          other_(shared.side[1 - me]),
          outbox_(shared.outbox[me].get()),
          inbox_(shared.outbox[1 - me].get()),
          a_(a),
          queue_(queue) {}

    alignas(64) const uint8_t me;

    /// Sends an offer to the other half. Never waits: with the ring full the message is held
    /// until there is room, for the other half may be stepped by this same thread.
    void send(uint32_t item, float bound) {
        if (sent_ - drainedByOther_ >= SplitShared::kRing) drainedByOther_ = drainedByOther();
        if (held_.empty() && sent_ - drainedByOther_ < SplitShared::kRing) {
            outbox_[sent_ & (SplitShared::kRing - 1)] = {item, bound};
            ++sent_;
        } else {
            held_.push_back({item, bound});
        }
    }

    /// What a step did: a batch of pops (kWorked), nothing because the half is idle or ahead
    /// of the other (kWaiting), or nothing ever again: both halves are idle with every message
    /// drained, or a thread failed (kDone).
    enum class Step { kWorked, kWaiting, kDone };

    /// Drains the inbox and, unless the half must wait, runs a batch of pops. Either thread
    /// may step a half, one at a time (see SplitTeam).
    VITREO_KERNEL Step step() {
        if (done_) return Step::kDone;
        sendHeld();
        pushes_ += drain();
        if (queue_.empty()) {
            flush();
            const bool idle = held_.empty();
            publish(idle);
            // Both idle, and each has drained all the other sent: nothing can wake either.
            const uint64_t theirs = other_.published.load(std::memory_order_acquire);
            if (idle && (theirs & kIdle) && (theirs & ~kIdle) == sent_ &&
                other_.sent.load(std::memory_order_acquire) == drained_) {
                done_ = true;
            }
            if (shared_.failed.load(std::memory_order_relaxed)) done_ = true;
            return done_ ? Step::kDone : Step::kWaiting;
        }
        publish(false);
        const uint32_t clock = queue_.floorKey();
        if (clock != clock_) mine_.clock.store(clock_ = clock, std::memory_order_relaxed);
        if (clock > SplitShared::kLead &&
            clock - SplitShared::kLead > other_.clock.load(std::memory_order_relaxed) &&
            !(other_.published.load(std::memory_order_relaxed) & kIdle) &&
            !shared_.failed.load(std::memory_order_relaxed)) {
            return Step::kWaiting;
        }
        // A run of pops between looks at the inbox: a message costs a cache line moving from
        // core to core, so offers are sent and read in batches. Timed (the time-stamp counter:
        // a few cycles), so the solver can move the cut toward the half that cost less: the
        // halves' costs per element differ with the material, and a core's speed with
        // whatever else the operating system runs on it.
        const uint64_t start = ticks();
        uint64_t moves = 0, pushes = 0;
        batch(moves, pushes, most_);
        moves_ += moves;
        pushes_ += pushes;
        flush();
        busy_ += ticks() - start;
        return Step::kWorked;
    }

    /// The half's counters, once done.
    AxisStats stats() const {
        AxisStats stats;
        stats.moves = moves_;
        stats.pushes = pushes_;
        stats.peakQueue = queue_.peak();
        stats.maxMovesPerElement = std::max<uint8_t>(most_, moves_ > 0 ? 1 : 0);
        return stats;
    }

    /// The time its batches took, in time-stamp counter ticks (or nanoseconds).
    double busy() const { return double(busy_); }

private:
    /// Up to kBatch pops and their visits. A loop with no call in it (see
    /// RadixQueue::tryPop): offers to the other half are held in `outgoing` and sent after it.
    /// Locals, not members: the byte stores of the loop could alias any member, which the
    /// compiler would then reload on every move.
    [[gnu::always_inline]] void batch(uint64_t& movesOut, uint64_t& pushesOut, uint8_t& most) {
        const AxisArrays a = a_;
        detail::RadixQueue& queue = queue_;
        ReservedPushes reserved{queue};
        SplitOutgoing outgoing(me);
        uint64_t moves = 0, pushes = 0;
        int budget = kBatch;
        for (;;) {
            uint64_t raw;
            while (budget > 0 && queue.tryPop(raw)) {
                --budget;
                const auto item = static_cast<uint32_t>(raw);
                float t;
                if (!takeTarget(a, queue, item, t)) continue;
                // Every move goes `Up`: no offer the other way exists to conflict with.
                const uint32_t e = item;
                moveTo(a, e, t, a.state[e], Up ? kUp : kDown, most);
                ++moves;
                if (a.owner[e] & kEdgeBit) [[unlikely]] {
                    pushes += queueNeighboursDir<Axis, Up>(a, e, t, reserved, outgoing);
                } else {
                    SplitInterior interior;
                    pushes += queueNeighboursDir<Axis, Up>(a, e, t, reserved, interior);
                }
            }
            if (budget == 0) break;
            queue.prepare();
            if (queue.empty()) break;
        }
        for (uint32_t i = 0; i < outgoing.count; ++i) {
            send(outgoing.messages[i].item, outgoing.messages[i].bound);
        }
        movesOut = moves;
        pushesOut = pushes;
    }
    static uint64_t ticks() {
#if defined(__x86_64__) || defined(__i386__)
        return __builtin_ia32_rdtsc();
#else
        return uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
    }
    uint64_t drainedByOther() const {
        return other_.published.load(std::memory_order_acquire) & ~kIdle;
    }
    /// Moves held messages into the ring, as far as there is room.
    void sendHeld() {
        if (held_.empty()) return;
        drainedByOther_ = drainedByOther();
        size_t n = 0;
        for (; n < held_.size() && sent_ - drainedByOther_ < SplitShared::kRing; ++n) {
            outbox_[sent_ & (SplitShared::kRing - 1)] = held_[n];
            ++sent_;
        }
        held_.erase(held_.begin(), held_.begin() + std::ptrdiff_t(n));
    }
    void flush() {
        if (sent_ != flushed_) {
            mine_.sent.store(sent_, std::memory_order_release);
            flushed_ = sent_;
        }
    }
    void publish(bool idle) {
        const uint64_t word = (idle ? kIdle : 0) | drained_;
        if (word != published_) {
            mine_.published.store(word, std::memory_order_release);
            published_ = word;
        }
    }
    /// Queues the offers the other half sent. Returns the number of pushes.
    uint32_t drain() {
        const uint64_t available = other_.sent.load(std::memory_order_acquire);
        uint32_t pushes = 0;
        for (; drained_ < available; ++drained_) {
            const SplitMessage m = inbox_[drained_ & (SplitShared::kRing - 1)];
            pushes += offer<Up>(a_, int32_t(m.item), m.bound, m.item, queue_, *this);
        }
        return pushes;
    }

    SplitShared& shared_;
    SplitShared::Side& mine_;
    SplitShared::Side& other_;
    SplitMessage* outbox_;
    const SplitMessage* inbox_;
    const AxisArrays a_;
    detail::RadixQueue& queue_;
    std::vector<SplitMessage> held_;  ///< sent while the ring was full
    uint64_t sent_ = 0, flushed_ = 0, drained_ = 0, drainedByOther_ = 0;
    uint64_t moves_ = 0, pushes_ = 0, busy_ = 0;
    uint64_t published_ = UINT64_MAX;
    uint32_t clock_ = 0;
    uint8_t most_ = 0;
    bool done_ = false;
};

/// How the two threads share a split axis's halves. Each first solves a whole axis of its
/// own; the first to finish steps both halves (the one behind catching up, so none is moved
/// twice for being early), until the second one arrives and takes the upper half. A thread
/// that other processes slow, or whose axis had more to do, so costs the other no idle time
/// (had the other two axes run side by side after the split, the faster thread would wait for
/// the slower at the end).
struct SplitTeam {
    std::atomic<int> arrived{0};
    std::atomic<bool> asked{false};   ///< the second thread asks for the upper half
    std::atomic<bool> handed{false};  ///< the first thread stepped it for the last time
};

/// Thread `t`'s share of the split's halves (see SplitTeam).
template <class Half>
void joinSplit(SplitTeam& team, Half& lower, Half& upper, const std::atomic<bool>& failed) {
    uint32_t spins = 0;
    auto relax = [&](bool worked) {
        if (worked) {
            spins = 0;
        } else {
            cpuRelax(spins);
        }
    };
    if (team.arrived.fetch_add(1, std::memory_order_acq_rel) == 0) {
        bool both = true;
        bool lowerDone = false, upperDone = false;
        while (!lowerDone || (both && !upperDone)) {
            if (both && team.asked.load(std::memory_order_acquire)) {
                both = false;
                team.handed.store(true, std::memory_order_release);
            }
            bool worked = false;
            if (!lowerDone) {
                const auto step = lower.step();
                lowerDone = step == Half::Step::kDone;
                worked |= step == Half::Step::kWorked;
            }
            if (both && !upperDone) {
                const auto step = upper.step();
                upperDone = step == Half::Step::kDone;
                worked |= step == Half::Step::kWorked;
            }
            relax(worked);
        }
        // Done before the other thread asked: its steps of the upper half find it done.
        if (both) team.handed.store(true, std::memory_order_release);
        return;
    }
    team.asked.store(true, std::memory_order_release);
    while (!team.handed.load(std::memory_order_acquire)) {
        if (failed.load(std::memory_order_relaxed)) return;
        cpuRelax(spins);
    }
    for (;;) {
        const auto step = upper.step();
        if (step == Half::Step::kDone) break;
        relax(step == Half::Step::kWorked);
    }
}

/// Sends each offer of the sponsors' visit to the queue of the half its element is in (the
/// visit runs on one thread, before the halves start).
struct RoutedQueue {
    const uint8_t* owner;
    std::array<detail::RadixQueue*, 2> queues;
    void push(uint32_t key, uint32_t payload) {
        queues[owner[payload] & kHalfBit]->push(key, payload);
    }
};

/// solveSplit (core/impl/SplitSolve.h) for a compile-time axis and direction: the sponsors'
/// visits on this thread, then the halves on two (see SplitTeam).
template <int Axis, bool Up>
bool solveSplitAxis(const AxisProblem& p, const uint8_t* owner, AxisScratch& scratch,
                    AxisStats& stats, std::array<double, 2>& busy, const BeforeSplit& beforeFirst,
                    const BeforeSplit& beforeSecond) {
    scratch.prepare(p.count, true);
    const AxisArrays a = orderedArrays(p, scratch, owner);
    // The sponsors' visits, as in solveOrdered, on this thread.
    placeSponsors(p, scratch);
    scratch.radix.clear();
    scratch.radix2.clear();
    RoutedQueue routed{owner, {&scratch.radix, &scratch.radix2}};
    WholeAxis whole;
    uint64_t against = 0, pushes = 0;
    for (const uint32_t s : p.sponsors) {
        pushes += queueNeighboursDir<Axis, Up>(a, s, a.x[s], routed, whole);
        against += queueNeighboursDir<Axis, !Up>(a, s, a.x[s], routed, whole);
    }
    auto giveUp = [&] {
        scratch.radix.clear();
        scratch.radix2.clear();
        return false;
    };
    if (against != 0) return giveUp();

    SplitShared shared;
    for (auto& box : shared.outbox) box = std::make_unique<SplitMessage[]>(SplitShared::kRing);
    SplitHalf<Axis, Up> lower(shared, 0, a, scratch.radix);
    SplitHalf<Axis, Up> upper(shared, 1, a, scratch.radix2);
    SplitTeam team;
    std::exception_ptr errorFirst, errorSecond;
    // Two plain threads, not TBB tasks: the halves must run at the same time (a task may wait
    // for a worker).
    auto run = [&](const BeforeSplit& before, std::exception_ptr& error) {
        try {
            before();
            joinSplit(team, lower, upper, shared.failed);
        } catch (...) {
            error = std::current_exception();
            shared.failed.store(true);
        }
    };
    std::thread helper;
    try {
        helper = std::thread(run, std::cref(beforeSecond), std::ref(errorSecond));
    } catch (const std::exception&) {  // no thread (system_error) or no memory for one
        return giveUp();
    }
    run(beforeFirst, errorFirst);
    helper.join();
    if (errorFirst) std::rethrow_exception(errorFirst);
    if (errorSecond) std::rethrow_exception(errorSecond);
    scratch.targetsClean = true;  // both halves ran their queues empty
    const AxisStats statsLower = lower.stats(), statsUpper = upper.stats();
    stats.moves = statsLower.moves + statsUpper.moves;
    stats.pushes = pushes + statsLower.pushes + statsUpper.pushes;
    stats.peakQueue = statsLower.peakQueue + statsUpper.peakQueue;
    stats.maxMovesPerElement =
        std::max(statsLower.maxMovesPerElement, statsUpper.maxMovesPerElement);
    busy = {lower.busy(), upper.busy()};
    return true;
}

}  // namespace

bool solveSplit(int axis, bool up, const AxisProblem& p, const uint8_t* owner, AxisScratch& scratch,
                AxisStats& stats, std::array<double, 2>& busy, const BeforeSplit& beforeFirst,
                const BeforeSplit& beforeSecond) {
    using Fn = bool (*)(const AxisProblem&, const uint8_t*, AxisScratch&, AxisStats&,
                        std::array<double, 2>&, const BeforeSplit&, const BeforeSplit&);
    static constexpr Fn kSolve[3][2] = {{solveSplitAxis<0, false>, solveSplitAxis<0, true>},
                                        {solveSplitAxis<1, false>, solveSplitAxis<1, true>},
                                        {solveSplitAxis<2, false>, solveSplitAxis<2, true>}};
    return kSolve[axis][up ? 1 : 0](p, owner, scratch, stats, busy, beforeFirst, beforeSecond);
}

size_t splitRingBytes() {
    return 2 * SplitShared::kRing * sizeof(SplitMessage);
}

}  // namespace vitreo::core::impl
