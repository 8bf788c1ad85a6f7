#include "core/posing.h"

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

std::vector<Transform> pose_figure(const Figure& f, const FigureState& state) {
    std::vector<Transform> global(f.segments.size(), state.location);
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
    return global;
}

std::vector<Transform> pose_figure(const Figure& f) { return pose_figure(f, initial_figure_state(f)); }

PosedScene pose_scene(const Scene& scene, const SceneState& state) {
    PosedScene posed;
    posed.figures.reserve(scene.figures.size());
    for (size_t fi = 0; fi < scene.figures.size(); ++fi) {
        const Figure& f = scene.figures[fi];
        const FigureState& fs = state.figures[fi];
        PosedFigure pf;
        pf.name = f.name;
        pf.location = fs.location;
        std::vector<Transform> global = pose_figure(f, fs);
        pf.segments.reserve(f.segments.size());
        for (size_t i = 0; i < f.segments.size(); ++i) {
            const Segment& s = f.segments[i];
            PosedSegment ps;
            ps.name = s.name;
            ps.global = global[i];
            ps.sites.reserve(s.sites.size());
            for (size_t k = 0; k < s.sites.size(); ++k)
                ps.sites.push_back(PosedSite{
                    s.sites[k].name, site_location(s, static_cast<int>(i), static_cast<int>(k), fs) * global[i]});
            ps.psurf = s.psurf;
            ps.materials = s.materials;
            if (s.is_light) {
                Imath::V3d origin(global[i][3][0], global[i][3][1], global[i][3][2]);
                posed.lights.push_back(PosedLight{f.name, s.name, origin, fs.light_colors[i], s.light_ambient});
            }
            pf.segments.push_back(std::move(ps));
        }
        pf.joints.reserve(f.joints.size());
        for (size_t j = 0; j < f.joints.size(); ++j)
            pf.joints.push_back(PosedJoint{fs.joints[j], joint_transform(f.joints[j], fs.joints[j])});
        posed.figures.push_back(std::move(pf));
    }
    posed.cameras = state.cameras;
    return posed;
}

PosedScene pose_scene(const Scene& scene) { return pose_scene(scene, initial_state(scene)); }

}  // namespace peabody
