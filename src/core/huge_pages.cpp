#include "core/huge_pages.h"

#include <sys/mman.h>

#include <cstdint>

namespace peabody {

namespace {

constexpr uintptr_t kHugePage = uintptr_t{2} << 20;

}  // namespace

void advise_huge_pages(const void* data, size_t bytes) {
#ifdef MADV_HUGEPAGE
    // Only whole huge pages can be backed by one; the range madvise takes
    // must start on a page boundary, so the 2 MB-aligned part of it is
    // advised (memory around it, which may belong to other allocations,
    // is left alone).
    const auto begin = (reinterpret_cast<uintptr_t>(data) + kHugePage - 1) & ~(kHugePage - 1);
    const auto end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHugePage - 1);
    if (data == nullptr || end <= begin) return;
    // A hint: EINVAL where the kernel has no transparent huge pages changes
    // nothing but the speed.
    (void)madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

}  // namespace peabody
