// The pose of a scene at one time, flat: numbers in buffers indexed by id,
// and no names. Names live once, in the scene description; whoever needs
// them reads the description and the pose together through a PoseView
// (pose_view.h).
//
//     SceneState ──pose_scene──> Pose ──EmbreeScene::update──> instances and lights moved
//                                     ──PoseView──> inspect, posture
//
// The ids are fixed by the description, so they are the same at every time:
//
//   segment id  every segment of every figure, figure by figure in order,
//               each figure's segments in order: figure f's segment s is
//               layout.first_segment(f) + s (the EXR id layer shows id + 1)
//   light id    the segments that are lights, in that same order
//   camera id   the index into SceneState::cameras: the declared cameras,
//               then those camera motions add
//
// A Pose is made once for a scene and posed into frame after frame: after
// the first frame, posing it again allocates nothing (posing.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/scene.h"
#include "core/transform.h"

namespace peabody {

// A segment of a scene: its figure's index, and its index in that figure.
struct SegmentRef {
    uint32_t figure = 0, segment = 0;
    bool operator==(const SegmentRef&) const = default;
};

// Which id each segment and light of a scene has: a function of the
// description alone (figures, their segment counts, which segments are
// lights), computed once.
class PoseLayout {
public:
    PoseLayout() = default;  // of a scene without figures
    explicit PoseLayout(const Scene& scene);

    size_t figure_count() const { return first_segment_.size() - 1; }
    size_t segment_count() const { return first_segment_.back(); }
    // The id of segment 0 of `figure`; its segments are the next segments_of(figure) ids.
    uint32_t first_segment(size_t figure) const { return first_segment_[figure]; }
    size_t segments_of(size_t figure) const { return first_segment_[figure + 1] - first_segment_[figure]; }
    uint32_t segment_id(size_t figure, size_t segment) const {
        return first_segment_[figure] + static_cast<uint32_t>(segment);
    }
    // The light segments, by light id.
    const std::vector<SegmentRef>& lights() const { return lights_; }

    // Whether this is the layout of `scene` (the same figures, segment counts
    // and lights), without allocating.
    bool fits(const Scene& scene) const;

private:
    std::vector<uint32_t> first_segment_{0};  // by figure, then the number of segments
    std::vector<SegmentRef> lights_;
};

// A light as posed: a point at the origin of its segment (docs/conventions.md "Lights").
struct LightPose {
    Imath::V3d position;
    Imath::V3d color, ambient;
};

// A camera as posed.
struct CameraPose {
    Transform global;  // camera frame -> world; looks down local -z, +y up
    double fov = 0;    // vertical field of view (rad)
    double vrpd = 0;   // view reference point depth (cm); 0 when unset
};

struct Pose {
    Pose() = default;
    // The layout of `scene`, every buffer sized for it (segments at the
    // identity, lights black) until posed.
    explicit Pose(const Scene& scene);

    PoseLayout layout;
    std::vector<Transform> segments;  // segment frame -> world, by segment id
    std::vector<LightPose> lights;    // by light id
    std::vector<CameraPose> cameras;  // by camera id
};

}  // namespace peabody
