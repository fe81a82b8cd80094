// One axis of a solve shared by two threads (see core/SplitSolve.cpp), as the driver
// (core/ChainMailSolver.cpp) calls it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>

#include "core/ChainMail.h"

namespace vitreo::core::impl {

/// Work for each of the two threads before they share the split axis (the other axes).
using BeforeSplit = std::function<void()>;

/// Solves axis `axis` with two threads, `owner` naming each element's half (see
/// core/impl/SolveState.h), when every sponsor moves the same way (`up`) and the sponsors'
/// visits find nothing to push the other way: this thread runs `beforeFirst`, the other
/// `beforeSecond`, then both share the halves. Returns false, with only the sponsors moved and
/// neither run, when the visits push the other way, or when no thread can be started.
/// `busy`: each half's batches' time. The result is the single-threaded solve's, bit for bit.
bool solveSplit(int axis, bool up, const AxisProblem& p, const uint8_t* owner, AxisScratch& scratch,
                AxisStats& stats, std::array<double, 2>& busy, const BeforeSplit& beforeFirst,
                const BeforeSplit& beforeSecond);

/// Bytes of the two message rings a split solve holds while it runs.
size_t splitRingBytes();

}  // namespace vitreo::core::impl
