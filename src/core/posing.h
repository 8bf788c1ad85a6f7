// Forward kinematics: scene description -> posed scene (NOTES.md "Posing").
//
//     global(site)      = location(site) * global(segment)
//     global(to site)   = J * global(from site)
//     global(root site) = figure location
//
// so a segment reached forward across a joint is
// location(to)^-1 * J * location(from) * global(parent), and one reached
// against the joint's direction uses J^-1. The posed scene is all the
// renderer needs and knows nothing of the language.
#pragma once

#include <memory>
#include <string>
#include <vector>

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

struct PosedFigure {
    std::string name;
    Transform location;
    std::vector<PosedSegment> segments;
};

struct PosedLight {
    std::string figure, segment;
    Imath::V3d position;
    Imath::V3d color, ambient;
};

struct PosedCamera {
    std::string name;
    Transform global;  // camera frame -> world; looks down local -z, +y up
    double fov = 0;    // vertical field of view (rad)
    double vrpd = 0;   // view reference point depth (cm); 0 when unset
};

struct PosedScene {
    std::vector<PosedFigure> figures;
    std::vector<PosedLight> lights;
    std::vector<PosedCamera> cameras;
};

// Global transforms of every segment of one figure, by segment index.
std::vector<Transform> pose_figure(const Figure& f);

PosedScene pose_scene(const Scene& scene);

}  // namespace peabody
