#include "core/posed_scene.h"

#include <fmt/format.h>

#include "core/error.h"

namespace peabody {

PosedScene posed_scene(const PoseView& view) {
    PosedScene posed;
    posed.figures.reserve(view.figure_count());
    for (size_t f = 0; f < view.figure_count(); ++f) {
        const FigureView figure = view.figure(f);
        PosedFigure pf;
        pf.name = figure.name();
        pf.location = figure.location();
        pf.segments.reserve(figure.segment_count());
        for (size_t s = 0; s < figure.segment_count(); ++s) {
            const SegmentView segment = figure.segment(s);
            PosedSegment ps;
            ps.name = segment.name();
            ps.global = segment.global();
            ps.sites.reserve(segment.site_count());
            for (size_t k = 0; k < segment.site_count(); ++k)
                ps.sites.push_back(PosedSite{segment.site_name(k), segment.site_global(k)});
            ps.psurf = segment.description().psurf;
            ps.materials = segment.description().materials;
            pf.segments.push_back(std::move(ps));
        }
        pf.joints.reserve(figure.joint_count());
        for (size_t j = 0; j < figure.joint_count(); ++j) {
            const JointView joint = figure.joint(j);
            pf.joints.push_back(PosedJoint{joint.displacement(), joint.transform()});
        }
        posed.figures.push_back(std::move(pf));
    }
    for (size_t l = 0; l < view.light_count(); ++l) {
        const LightView light = view.light(l);
        posed.lights.push_back(
            PosedLight{light.figure_name(), light.segment_name(), light.position(), light.color(), light.ambient()});
    }
    for (size_t c = 0; c < view.camera_count(); ++c) {
        const CameraView camera = view.camera(c);
        posed.cameras.push_back(PosedCamera{camera.name(), camera.global(), camera.fov(), camera.vrpd(), camera.window()});
    }
    return posed;
}

PosedScene posed_scene(const Scene& scene, const SceneState& state) {
    Pose pose(scene);
    pose_scene(scene, state, pose);
    return posed_scene(PoseView(scene, pose, state));
}

PosedScene posed_scene(const Scene& scene) { return posed_scene(scene, initial_state(scene)); }

DescribedPose describe(const PosedScene& posed) {
    DescribedPose out;
    Scene& scene = out.scene;
    scene.figures.reserve(posed.figures.size());
    for (const PosedFigure& pf : posed.figures) {
        Figure& figure = scene.figures.emplace_back();
        figure.name = pf.name;
        figure.location = pf.location;
        figure.segments.reserve(pf.segments.size());
        for (const PosedSegment& ps : pf.segments) {
            figure.segment_index.emplace(ps.name, figure.segments.size());
            Segment& segment = figure.segments.emplace_back();
            segment.name = ps.name;
            segment.psurf = ps.psurf;
            segment.materials = ps.materials;
        }
    }
    // A hand-built posed scene names its lights' segments: the one place
    // names are matched, and only to make the description.
    std::vector<SegmentRef> named;
    for (const PosedLight& l : posed.lights) {
        bool found = false;
        for (size_t f = 0; f < scene.figures.size() && !found; ++f) {
            Figure& figure = scene.figures[f];
            if (figure.name != l.figure) continue;
            auto it = figure.segment_index.find(l.segment);
            if (it == figure.segment_index.end()) continue;
            Segment& segment = figure.segments[it->second];
            if (segment.is_light) throw Error(fmt::format("two lights on segment {}.{}", l.figure, l.segment));
            segment.is_light = true;
            segment.light_color = l.color;
            segment.light_ambient = l.ambient;
            named.push_back(SegmentRef{static_cast<uint32_t>(f), static_cast<uint32_t>(it->second)});
            found = true;
        }
        if (!found) throw Error(fmt::format("light {}.{} names no segment of the posed scene", l.figure, l.segment));
    }
    const PoseLayout layout(scene);
    if (layout.lights() != named)
        throw Error("the posed scene's lights are not in the order of their segments (figure by figure)");
    out.pose = flat_pose(posed, layout);
    return out;
}

Pose flat_pose(const PosedScene& posed, const PoseLayout& layout) {
    bool fits = posed.figures.size() == layout.figure_count() && posed.lights.size() == layout.lights().size();
    for (size_t f = 0; fits && f < posed.figures.size(); ++f) fits = posed.figures[f].segments.size() == layout.segments_of(f);
    if (!fits) throw Error("the posed scene does not have the figures, segments and lights of the scene described");
    Pose pose;
    pose.layout = layout;
    pose.segments.reserve(layout.segment_count());
    for (const PosedFigure& pf : posed.figures)
        for (const PosedSegment& ps : pf.segments) pose.segments.push_back(ps.global);
    for (const PosedLight& l : posed.lights) pose.lights.push_back(LightPose{l.position, l.color, l.ambient});
    for (const PosedCamera& c : posed.cameras) pose.cameras.push_back(CameraPose{c.global, c.fov, c.vrpd});
    return pose;
}

}  // namespace peabody
