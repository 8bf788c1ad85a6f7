#include "core/pose.h"

namespace peabody {

PoseLayout::PoseLayout(const Scene& scene) {
    first_segment_.reserve(scene.figures.size() + 1);
    uint32_t next = 0;
    for (size_t f = 0; f < scene.figures.size(); ++f) {
        const Figure& figure = scene.figures[f];
        for (size_t s = 0; s < figure.segments.size(); ++s)
            if (figure.segments[s].is_light) lights_.push_back(SegmentRef{static_cast<uint32_t>(f), static_cast<uint32_t>(s)});
        next += static_cast<uint32_t>(figure.segments.size());
        first_segment_.push_back(next);
    }
}

bool PoseLayout::fits(const Scene& scene) const {
    if (scene.figures.size() != figure_count()) return false;
    size_t light = 0;
    for (size_t f = 0; f < scene.figures.size(); ++f) {
        const Figure& figure = scene.figures[f];
        if (figure.segments.size() != segments_of(f)) return false;
        for (size_t s = 0; s < figure.segments.size(); ++s) {
            if (!figure.segments[s].is_light) continue;
            if (light == lights_.size() || !(lights_[light] == SegmentRef{static_cast<uint32_t>(f), static_cast<uint32_t>(s)}))
                return false;
            ++light;
        }
    }
    return light == lights_.size();
}

Pose::Pose(const Scene& scene)
    : layout(scene), segments(layout.segment_count()), lights(layout.lights().size()), cameras(scene.cameras.size()) {}

}  // namespace peabody
