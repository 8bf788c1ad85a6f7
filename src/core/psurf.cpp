#include "core/psurf.h"

#include <algorithm>

namespace peabody {

uint32_t Psurf::attribute_count() const {
    if (face_attribute.empty()) return 0;
    uint32_t highest = *std::max_element(face_attribute.begin(), face_attribute.end());
    // Saturate rather than wrap: a count of 0 would claim the psurf uses no attribute.
    return highest == UINT32_MAX ? UINT32_MAX : highest + 1;
}

}  // namespace peabody
