// The machine's physical memory: what inputs are measured against before anything large is
// allocated.
#pragma once

#include <unistd.h>

namespace vitreo {

/// Bytes of physical memory (8 GB when the system does not say).
inline double physicalMemoryBytes() {
    const long pages = sysconf(_SC_PHYS_PAGES), pageSize = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && pageSize > 0 ? double(pages) * double(pageSize) : 8e9;
}

}  // namespace vitreo
