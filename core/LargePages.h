// Storage for the per-element arrays of the lattice and the solver (positions, neighbour rows,
// materials, solve state): tens of megabytes, read in the scattered order of a ChainMail wave
// front. With 4 KiB pages a wave front of a 128^3 lattice spans about a thousand pages, as
// many as the processor's second-level TLB holds, so most of its loads would walk the page
// tables. Blocks of 2 MiB and more are therefore aligned to 2 MiB and advised for transparent
// huge pages (madvise(MADV_HUGEPAGE); the Debian default is to give them only when asked),
// before their first touch. A hint: where the kernel declines, the pages stay 4 KiB. The tail
// beyond the last whole huge page (an array of 2^21 floats and one more element: 4 bytes) is
// advised against them, so it takes 4 KiB pages, not another 2 MiB.
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

namespace vitreo::core {

template <class T>
class LargePageAllocator {
public:
    using value_type = T;
    static constexpr size_t kHugePage = size_t{2} << 20;

    LargePageAllocator() = default;
    template <class U>
    LargePageAllocator(const LargePageAllocator<U>&) noexcept {}

    T* allocate(size_t n) {
        if (n > std::numeric_limits<size_t>::max() / sizeof(T) - kHugePage) {
            throw std::bad_array_new_length();
        }
        const size_t bytes = n * sizeof(T);
        if (bytes < kHugePage) return static_cast<T*>(::operator new(bytes));
        const size_t rounded = (bytes + kHugePage - 1) & ~(kHugePage - 1);
        void* p = std::aligned_alloc(kHugePage, rounded);
        if (!p) throw std::bad_alloc();
        const size_t whole = bytes & ~(kHugePage - 1);
#ifdef MADV_HUGEPAGE
        madvise(p, whole, MADV_HUGEPAGE);  // advice only: failure leaves 4 KiB pages
        if (whole < rounded)
            madvise(static_cast<char*>(p) + whole, rounded - whole, MADV_NOHUGEPAGE);
#endif
        return static_cast<T*>(p);
    }
    void deallocate(T* p, size_t n) noexcept {
        if (n * sizeof(T) < kHugePage) {
            ::operator delete(p);
        } else {
            std::free(p);
        }
    }
    /// Bytes an allocation of n elements holds once touched: from 2 MiB, its whole huge pages
    /// and its tail rounded up to 4 KiB pages.
    static size_t footprint(size_t n) {
        const size_t bytes = n * sizeof(T);
        if (bytes < kHugePage) return bytes;
        constexpr size_t kPage = 4096;
        return (bytes & ~(kHugePage - 1)) + ((bytes % kHugePage + kPage - 1) & ~(kPage - 1));
    }
    friend bool operator==(const LargePageAllocator&, const LargePageAllocator&) {
        return true;
    }
};

/// A vector whose storage is advised for huge pages once it reaches 2 MiB.
template <class T>
using LargeVector = std::vector<T, LargePageAllocator<T>>;

/// Bytes a LargeVector's storage holds.
template <class T>
size_t footprint(const LargeVector<T>& v) {
    return LargePageAllocator<T>::footprint(v.capacity());
}

}  // namespace vitreo::core
