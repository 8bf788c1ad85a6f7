// Large buffers backed by 2 MB pages.
//
// Every fresh 4 KB page costs a page fault when it is first written; in the
// virtual machines peabody often runs on, that is 10 to 20 microseconds, so
// filling 100 MB of fresh memory costs close to half a second in faults
// alone, more than the work that fills it. Transparent huge pages take one
// fault per 2 MB instead. Where the kernel's setting is "madvise" (as on
// many distributions) a range must ask for them; this asks. Embree asks the
// same for its own memory.
#pragma once

#include <cstddef>
#include <vector>

namespace peabody {

// Asks that the whole 2 MB pages inside [data, data + bytes) be backed by
// huge pages when first touched. A hint: nothing happens for a range too
// small to hold one, or where the kernel does not offer them.
void advise_huge_pages(const void* data, size_t bytes);

// v.reserve(n), with the reserved storage advised as above: for the
// multi-megabyte arrays that are filled once and then read (render meshes,
// psurf nodes and faces).
template <class T, class A>
void reserve_huge(std::vector<T, A>& v, size_t n) {
    v.reserve(n);
    advise_huge_pages(v.data(), v.capacity() * sizeof(T));
}

}  // namespace peabody
