#include "core/pose_view.h"

namespace peabody {

Transform SegmentView::site_global(size_t k) const {
    return site_location(*description_, static_cast<int>(index_), static_cast<int>(k), *state_) * *global_;
}

}  // namespace peabody
