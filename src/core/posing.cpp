#include "core/posing.h"

#include <algorithm>
#include <cmath>

namespace peabody {

namespace {

Transform inverse(const Transform& m) {
    // Site locations and joint transforms are rigid in practice, but a user
    // may write any matrix; a singular one has no inverse and poses as is.
    if (std::abs(m.determinant()) < 1e-300) return m;
    return m.gjInverse();
}

}  // namespace

Transform site_location(const Segment& s, int segment, int site, const FigureState& state) {
    if (site < 0) return Transform();
    for (const SiteMove& m : state.moved_sites)
        if (m.segment == segment && m.site == site) return m.location;
    return s.sites[static_cast<size_t>(site)].location;
}

FigureState initial_figure_state(const Figure& f) {
    FigureState s;
    s.location = f.location;
    s.joints.reserve(f.joints.size());
    for (const Joint& j : f.joints) s.joints.push_back(JointState{j.values, j.free_transform});
    s.light_colors.reserve(f.segments.size());
    for (const Segment& seg : f.segments) s.light_colors.push_back(seg.light_color);
    return s;
}

SceneState initial_state(const Scene& scene) {
    SceneState s;
    s.figures.reserve(scene.figures.size());
    for (const Figure& f : scene.figures) s.figures.push_back(initial_figure_state(f));
    for (const Camera& c : scene.cameras) s.cameras.push_back(PosedCamera{c.name, c.location, c.fov, c.vrpd, c.window});
    return s;
}

Transform joint_transform(const Joint& j, const JointState& s) {
    return j.has_type ? joint_transform(j.type, s.values) : s.free_transform;
}

void pose_figure(const Figure& f, const FigureState& state, std::span<Transform> global) {
    // A segment no step places stays at the figure's location.
    std::fill(global.begin(), global.end(), state.location);
    for (const PoseStep& step : f.plan) {
        const Segment& seg = f.segments[static_cast<size_t>(step.segment)];
        if (step.joint < 0) {
            // The root segment hangs from its root site; a tree not connected
            // to the root starts at the figure's location.
            if (step.segment == f.root_segment)
                global[static_cast<size_t>(step.segment)] =
                    inverse(site_location(seg, step.segment, f.root_site, state)) * state.location;
            else
                global[static_cast<size_t>(step.segment)] = state.location;
            continue;
        }
        const Joint& j = f.joints[static_cast<size_t>(step.joint)];
        const Segment& from = f.segments[static_cast<size_t>(j.from_segment)];
        const Segment& to = f.segments[static_cast<size_t>(j.to_segment)];
        Transform jt = joint_transform(j, state.joints[static_cast<size_t>(step.joint)]);
        if (step.forward) {
            Transform from_site =
                site_location(from, j.from_segment, j.from_site, state) * global[static_cast<size_t>(j.from_segment)];
            global[static_cast<size_t>(j.to_segment)] =
                inverse(site_location(to, j.to_segment, j.to_site, state)) * jt * from_site;
        } else {
            Transform to_site =
                site_location(to, j.to_segment, j.to_site, state) * global[static_cast<size_t>(j.to_segment)];
            global[static_cast<size_t>(j.from_segment)] =
                inverse(site_location(from, j.from_segment, j.from_site, state)) * inverse(jt) * to_site;
        }
    }
}

std::vector<Transform> pose_figure(const Figure& f, const FigureState& state) {
    std::vector<Transform> global(f.segments.size());
    pose_figure(f, state, global);
    return global;
}

std::vector<Transform> pose_figure(const Figure& f) { return pose_figure(f, initial_figure_state(f)); }

void pose_scene(const Scene& scene, const SceneState& state, Pose& pose) {
    if (!pose.layout.fits(scene)) pose = Pose(scene);
    const PoseLayout& layout = pose.layout;
    // Each figure writes its own range of the segments: no vector per figure.
    for (size_t f = 0; f < scene.figures.size(); ++f)
        pose_figure(scene.figures[f], state.figures[f],
                    std::span<Transform>(pose.segments).subspan(layout.first_segment(f), layout.segments_of(f)));
    // A light is the point at its segment's origin.
    for (size_t l = 0; l < layout.lights().size(); ++l) {
        const SegmentRef at = layout.lights()[l];
        const Transform& global = pose.segments[layout.segment_id(at.figure, at.segment)];
        LightPose& light = pose.lights[l];
        light.position = Imath::V3d(global[3][0], global[3][1], global[3][2]);
        light.color = state.figures[at.figure].light_colors[at.segment];
        light.ambient = scene.figures[at.figure].segments[at.segment].light_ambient;
    }
    pose.cameras.resize(state.cameras.size());
    for (size_t c = 0; c < state.cameras.size(); ++c) {
        const PosedCamera& camera = state.cameras[c];
        pose.cameras[c] = CameraPose{camera.global, camera.fov, camera.vrpd};
    }
}

}  // namespace peabody
