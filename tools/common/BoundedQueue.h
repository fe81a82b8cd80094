// A bounded queue between two threads of a pipeline: push blocks while it is full, pop while it
// is empty; close() ends it for both sides (pop drains what is left, then returns nothing).
#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>

namespace vitreo {

template <class T>
class BoundedQueue {
public:
    explicit BoundedQueue(std::size_t capacity) : mCapacity(capacity) {}

    /// False, and `value` dropped, once the queue is closed.
    bool push(T value) {
        std::unique_lock lock(mMutex);
        mNotFull.wait(lock, [&] { return mClosed || mItems.size() < mCapacity; });
        if (mClosed) return false;
        mItems.push_back(std::move(value));
        mNotEmpty.notify_one();
        return true;
    }

    /// The oldest item; nothing once the queue is closed and empty.
    std::optional<T> pop() {
        std::unique_lock lock(mMutex);
        mNotEmpty.wait(lock, [&] { return mClosed || !mItems.empty(); });
        if (mItems.empty()) return std::nullopt;
        T value = std::move(mItems.front());
        mItems.pop_front();
        mNotFull.notify_one();
        return value;
    }

    void close() {
        std::lock_guard lock(mMutex);
        mClosed = true;
        mNotEmpty.notify_all();
        mNotFull.notify_all();
    }

private:
    std::size_t mCapacity;
    std::deque<T> mItems;
    bool mClosed = false;
    std::mutex mMutex;
    std::condition_variable mNotEmpty, mNotFull;
};

}  // namespace vitreo
