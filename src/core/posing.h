// Forward kinematics: scene description + state -> pose (docs/conventions.md "Posing").
//
//     global(site)      = location(site) * global(segment)
//     global(to site)   = J * global(from site)
//     global(root site) = figure location
//
// so a segment reached forward across a joint is
// location(to)^-1 * J * location(from) * global(parent), and one reached
// against the joint's direction uses J^-1. The pose (pose.h) is all the
// renderer needs: numbers by id, no names, nothing of the language.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/scene.h"

namespace peabody {

// A joint's displacement: one value per degree of freedom (rad or cm) for a
// typed joint, a transform for a joint without type.
struct JointState {
    std::vector<double> values;
    Transform free_transform;
};

// A site moved away from its declared location (a path's point site).
struct SiteMove {
    int segment = -1, site = -1;
    Transform location;  // relative to its segment
};

struct FigureState {
    Transform location;
    std::vector<JointState> joints;        // by joint index
    std::vector<SiteMove> moved_sites;     // few: one per animated path
    std::vector<Imath::V3d> light_colors;  // by segment index (used for lights)
};

struct PosedCamera {
    std::string name;
    Transform global;  // camera frame -> world; looks down local -z, +y up
    double fov = 0;    // vertical field of view (rad)
    double vrpd = 0;   // view reference point depth (cm); 0 when unset
    std::string window;
};

struct SceneState {
    std::vector<FigureState> figures;  // by figure index
    std::vector<PosedCamera> cameras;  // the declared ones, then any a camera motion adds
};

// The description's own values: no motion applied.
SceneState initial_state(const Scene& scene);

// J of a joint with the given displacement.
Transform joint_transform(const Joint& j, const JointState& s);

FigureState initial_figure_state(const Figure& f);

// Site `site` of segment `s` (index `segment`) in its segment's frame: as
// the state has moved it, else as declared; the identity for site -1.
Transform site_location(const Segment& s, int segment, int site, const FigureState& state);

// The global transform of every segment of one figure, by segment index,
// written into `global` (f.segments.size() of them: a figure's range of a
// Pose's segments, say). Allocates nothing.
void pose_figure(const Figure& f, const FigureState& state, std::span<Transform> global);
// The same, returned.
std::vector<Transform> pose_figure(const Figure& f, const FigureState& state);
std::vector<Transform> pose_figure(const Figure& f);

// `scene` posed in `state` (as Animation::state_at gives it, or
// initial_state) into `pose`: every segment's global transform, every
// light's position, colour and ambient, every camera, by id (pose.h). A
// pose made for another scene (or none) is made for this one first; after
// that, posing into it again allocates nothing, unless the state has more
// cameras than the last.
void pose_scene(const Scene& scene, const SceneState& state, Pose& pose);

}  // namespace peabody
