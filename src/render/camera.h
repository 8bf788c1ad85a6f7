// The pinhole camera rays are generated from (docs/conventions.md "Camera"): a global
// transform with the site convention, looking down its local -z axis with +y
// up, and a vertical field of view.
#pragma once

#include <Imath/ImathBox.h>
#include <Imath/ImathMatrix.h>
#include <Imath/ImathVec.h>

namespace peabody {

struct RenderCamera {
    Imath::M44d camera_to_world;  // row-vector, translation in the bottom row
    double fov = 0.698131700797732;  // vertical field of view (rad)
    int width = 0, height = 0;

    Imath::V3d origin() const { return Imath::V3d(camera_to_world[3][0], camera_to_world[3][1], camera_to_world[3][2]); }
    // The unit world direction through film position (fx, fy), in pixels from
    // the top-left corner of the image.
    Imath::V3d direction(double fx, double fy) const;

    // OpenEXR's standard attributes (ImfStandardAttributes.h): camera space
    // there is left-handed, looking down +z; NDC runs from (0,0) at the
    // display window's top-left to (1,1) at its bottom-right.
    Imath::M44d world_to_camera_exr() const;
    Imath::M44d world_to_ndc() const;
};

// A camera's rays as a float basis, worked out once per image: the world
// direction (not unit length) through film position (fx, fy) is
// base + fx * dx + fy * dy, and a hit at distance t along it lies at depth
// t * (direction . forward) in front of the camera.
struct CameraBasis {
    float origin[3];
    float base[3], dx[3], dy[3];
    float forward[3];  // unit view axis
};
CameraBasis camera_basis(const RenderCamera& camera);

// A camera looking at `target` from `eye`, with world +y up (docs/conventions.md
// "World axes").
Imath::M44d look_at(const Imath::V3d& eye, const Imath::V3d& target);

// The automatic framing used when a scene has no camera: a three-quarter view
// from the front right, 30 degrees above, far enough back that the bounds'
// bounding sphere fits the narrower of the two fields of view.
RenderCamera frame_bounds(const Imath::Box3d& bounds, int width, int height, double fov);

}  // namespace peabody
