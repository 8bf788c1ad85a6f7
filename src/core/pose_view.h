// A scene description and one of its poses, read together: each figure,
// segment, site, joint, light and camera with its name (from the
// description) and where it is (from the Pose, and from the SceneState it
// was posed from for what a pose does not hold: figure locations, joint
// displacements, moved sites, camera names). For `peabody inspect`, `peabody
// posture` and tests; the renderer reads the Pose by id alone.
//
// Nothing is copied: a view is a few pointers, valid while the scene, the
// pose and the state it was made from live. A site's global transform is
// computed when asked, as posing defines it: location(site) * global(segment).
#pragma once

#include <cstddef>
#include <string>

#include "core/pose.h"
#include "core/posing.h"
#include "core/scene.h"

namespace peabody {

class SegmentView {
public:
    SegmentView(const Segment& description, const FigureState& state, size_t index, uint32_t id, const Transform& global)
        : description_(&description), state_(&state), index_(index), id_(id), global_(&global) {}

    const std::string& name() const { return description_->name; }
    const Segment& description() const { return *description_; }
    size_t index() const { return index_; }  // in its figure
    uint32_t id() const { return id_; }      // segment id (pose.h)
    const Transform& global() const { return *global_; }

    size_t site_count() const { return description_->sites.size(); }
    const std::string& site_name(size_t k) const { return description_->sites[k].name; }
    Transform site_global(size_t k) const;

private:
    const Segment* description_;
    const FigureState* state_;
    size_t index_;
    uint32_t id_;
    const Transform* global_;
};

class JointView {
public:
    JointView(const Joint& description, const JointState& displacement)
        : description_(&description), displacement_(&displacement) {}

    const std::string& name() const { return description_->name; }
    const Joint& description() const { return *description_; }
    const JointState& displacement() const { return *displacement_; }
    Transform transform() const { return joint_transform(*description_, *displacement_); }  // J

private:
    const Joint* description_;
    const JointState* displacement_;
};

class FigureView {
public:
    FigureView(const Figure& description, const FigureState& state, const Pose& pose, size_t index)
        : description_(&description), state_(&state), pose_(&pose), index_(index) {}

    const std::string& name() const { return description_->name; }
    const Figure& description() const { return *description_; }
    const FigureState& state() const { return *state_; }
    size_t index() const { return index_; }
    const Transform& location() const { return state_->location; }

    size_t segment_count() const { return description_->segments.size(); }
    SegmentView segment(size_t s) const {
        const uint32_t id = pose_->layout.segment_id(index_, s);
        return SegmentView(description_->segments[s], *state_, s, id, pose_->segments[id]);
    }
    size_t joint_count() const { return description_->joints.size(); }
    JointView joint(size_t j) const { return JointView(description_->joints[j], state_->joints[j]); }

private:
    const Figure* description_;
    const FigureState* state_;
    const Pose* pose_;
    size_t index_;
};

class LightView {
public:
    LightView(const Figure& figure, const Segment& segment, const LightPose& pose)
        : figure_(&figure), segment_(&segment), pose_(&pose) {}

    const std::string& figure_name() const { return figure_->name; }
    const std::string& segment_name() const { return segment_->name; }
    const Imath::V3d& position() const { return pose_->position; }
    const Imath::V3d& color() const { return pose_->color; }
    const Imath::V3d& ambient() const { return pose_->ambient; }

private:
    const Figure* figure_;
    const Segment* segment_;
    const LightPose* pose_;
};

class CameraView {
public:
    CameraView(const PosedCamera& state, const CameraPose& pose) : state_(&state), pose_(&pose) {}

    const std::string& name() const { return state_->name; }
    const std::string& window() const { return state_->window; }
    const Transform& global() const { return pose_->global; }
    double fov() const { return pose_->fov; }
    double vrpd() const { return pose_->vrpd; }

private:
    const PosedCamera* state_;
    const CameraPose* pose_;
};

class PoseView {
public:
    // `pose` as pose_scene made it from `scene` in `state`.
    PoseView(const Scene& scene, const Pose& pose, const SceneState& state)
        : scene_(&scene), pose_(&pose), state_(&state) {}

    const Scene& scene() const { return *scene_; }
    const Pose& pose() const { return *pose_; }
    const SceneState& state() const { return *state_; }

    size_t figure_count() const { return scene_->figures.size(); }
    FigureView figure(size_t f) const { return FigureView(scene_->figures[f], state_->figures[f], *pose_, f); }

    size_t light_count() const { return pose_->lights.size(); }
    LightView light(size_t l) const {
        const SegmentRef at = pose_->layout.lights()[l];
        const Figure& figure = scene_->figures[at.figure];
        return LightView(figure, figure.segments[at.segment], pose_->lights[l]);
    }

    size_t camera_count() const { return pose_->cameras.size(); }
    CameraView camera(size_t c) const { return CameraView(state_->cameras[c], pose_->cameras[c]); }

private:
    const Scene* scene_;
    const Pose* pose_;
    const SceneState* state_;
};

}  // namespace peabody
