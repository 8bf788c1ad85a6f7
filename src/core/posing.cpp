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

Transform site_location(const Segment& s, int site) {
    return site >= 0 ? s.sites[static_cast<size_t>(site)].location : Transform();
}

}  // namespace

std::vector<Transform> pose_figure(const Figure& f) {
    std::vector<Transform> global(f.segments.size(), f.location);
    for (const PoseStep& step : f.plan) {
        const Segment& seg = f.segments[static_cast<size_t>(step.segment)];
        if (step.joint < 0) {
            // The root segment hangs from its root site; a tree not connected
            // to the root starts at the figure's location.
            if (step.segment == f.root_segment)
                global[static_cast<size_t>(step.segment)] = inverse(site_location(seg, f.root_site)) * f.location;
            else
                global[static_cast<size_t>(step.segment)] = f.location;
            continue;
        }
        const Joint& j = f.joints[static_cast<size_t>(step.joint)];
        const Segment& from = f.segments[static_cast<size_t>(j.from_segment)];
        const Segment& to = f.segments[static_cast<size_t>(j.to_segment)];
        Transform jt = j.transform();
        if (step.forward) {
            Transform from_site = site_location(from, j.from_site) * global[static_cast<size_t>(j.from_segment)];
            global[static_cast<size_t>(j.to_segment)] = inverse(site_location(to, j.to_site)) * jt * from_site;
        } else {
            Transform to_site = site_location(to, j.to_site) * global[static_cast<size_t>(j.to_segment)];
            global[static_cast<size_t>(j.from_segment)] = inverse(site_location(from, j.from_site)) * inverse(jt) * to_site;
        }
    }
    return global;
}

PosedScene pose_scene(const Scene& scene) {
    PosedScene posed;
    for (const Figure& f : scene.figures) {
        PosedFigure pf;
        pf.name = f.name;
        pf.location = f.location;
        std::vector<Transform> global = pose_figure(f);
        for (size_t i = 0; i < f.segments.size(); ++i) {
            const Segment& s = f.segments[i];
            PosedSegment ps;
            ps.name = s.name;
            ps.global = global[i];
            for (const Site& site : s.sites) ps.sites.push_back(PosedSite{site.name, site.location * global[i]});
            ps.psurf = s.psurf;
            ps.materials = s.materials;
            if (s.is_light) {
                Imath::V3d origin(global[i][3][0], global[i][3][1], global[i][3][2]);
                posed.lights.push_back(PosedLight{f.name, s.name, origin, s.light_color, s.light_ambient});
            }
            pf.segments.push_back(std::move(ps));
        }
        posed.figures.push_back(std::move(pf));
    }
    for (const Camera& c : scene.cameras) posed.cameras.push_back(PosedCamera{c.name, c.location, c.fov, c.vrpd});
    return posed;
}

}  // namespace peabody
