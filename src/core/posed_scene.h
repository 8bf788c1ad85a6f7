// A posed scene with its names: every figure, segment, site, joint, light
// and camera copied into one value. A convenience for tests (compare two
// poses, look a segment up by name) and for scenes built by hand without a
// description (bench/render_bench.cpp). The renderer, `inspect` and
// `posture` never build one: they read a Pose by id, and names through a
// PoseView (pose_view.h).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/pose_view.h"
#include "core/posing.h"
#include "core/scene.h"

namespace peabody {

struct PosedSite {
    std::string name;
    Transform global;
};

struct PosedSegment {
    std::string name;
    Transform global;
    std::vector<PosedSite> sites;
    std::shared_ptr<const Psurf> psurf;
    std::vector<Material> materials;
};

struct PosedJoint {
    JointState displacement;
    Transform transform;  // J
};

struct PosedFigure {
    std::string name;
    Transform location;
    std::vector<PosedSegment> segments;
    std::vector<PosedJoint> joints;
};

struct PosedLight {
    std::string figure, segment;
    Imath::V3d position;
    Imath::V3d color, ambient;
};

struct PosedScene {
    std::vector<PosedFigure> figures;
    std::vector<PosedLight> lights;  // by light id
    std::vector<PosedCamera> cameras;
};

// Everything `view` shows, copied.
PosedScene posed_scene(const PoseView& view);
// `scene` posed in `state` (pose_scene), copied.
PosedScene posed_scene(const Scene& scene, const SceneState& state);
PosedScene posed_scene(const Scene& scene);  // the initial state

// A posed scene built by hand, as a description and its flat pose: each
// figure and segment with its name, psurf and materials, the segments the
// lights name made lights, and the pose the posed scene gives (segment
// globals, lights and cameras as written in it).
// Throws an Error when a light names no segment, or the lights are not in
// the order of their segments (light ids, pose.h).
struct DescribedPose {
    Scene scene;
    Pose pose;
};
DescribedPose describe(const PosedScene& posed);

// The flat pose of a posed scene built by hand, for a description that
// describe() made from one of the same figures, segments and lights.
// Throws an Error when the counts differ from `layout`'s.
Pose flat_pose(const PosedScene& posed, const PoseLayout& layout);

}  // namespace peabody
