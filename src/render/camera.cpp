#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace peabody {

namespace {

// The basis in double: the camera-space direction through (fx, fy) is
// ((2 fx / W - 1) t a, (1 - 2 fy / H) t, -1), with t the tangent of half the
// vertical field of view and a the aspect ratio, a linear function of fx and
// fy; the camera's rows turn it into world space (row vectors).
struct Basis {
    Imath::V3d base, dx, dy;
};

Basis basis_of(const RenderCamera& c) {
    const double t = std::tan(c.fov / 2), a = static_cast<double>(c.width) / c.height;
    const Imath::M44d& m = c.camera_to_world;
    const Imath::V3d right(m[0][0], m[0][1], m[0][2]), up(m[1][0], m[1][1], m[1][2]), back(m[2][0], m[2][1], m[2][2]);
    return Basis{right * (-t * a) + up * t - back, right * (2 * t * a / c.width), up * (-2 * t / c.height)};
}

}  // namespace

Imath::V3d RenderCamera::direction(double fx, double fy) const {
    const Basis b = basis_of(*this);
    return (b.base + b.dx * fx + b.dy * fy).normalized();
}

CameraBasis camera_basis(const RenderCamera& camera) {
    const Basis b = basis_of(camera);
    const Imath::V3d o = camera.origin();
    Imath::V3d forward;
    camera.camera_to_world.multDirMatrix(Imath::V3d(0, 0, -1), forward);
    forward.normalize();
    CameraBasis cb;
    for (int c = 0; c < 3; ++c) {
        cb.origin[c] = static_cast<float>(o[c]);
        cb.base[c] = static_cast<float>(b.base[c]);
        cb.dx[c] = static_cast<float>(b.dx[c]);
        cb.dy[c] = static_cast<float>(b.dy[c]);
        cb.forward[c] = static_cast<float>(forward[c]);
    }
    return cb;
}

Imath::M44d RenderCamera::world_to_camera_exr() const {
    Imath::M44d flip;  // peabody looks down -z, OpenEXR's camera space down +z
    flip[2][2] = -1;
    return camera_to_world.inverse() * flip;
}

Imath::M44d RenderCamera::world_to_ndc() const {
    const double t = std::tan(fov / 2), aspect = static_cast<double>(width) / height;
    // Row-vector projection from OpenEXR camera space: w = z, x/w and y/w
    // land in [0,1] across the image, y pointing down.
    Imath::M44d p(0.5 / (t * aspect), 0, 0, 0,  //
                  0, -0.5 / t, 0, 0,            //
                  0.5, 0.5, 0, 1,               //
                  0, 0, 1, 0);
    return world_to_camera_exr() * p;
}

Imath::M44d look_at(const Imath::V3d& eye, const Imath::V3d& target) {
    Imath::V3d back = (eye - target).normalized();
    Imath::V3d up(0, 1, 0);
    if (std::abs(back.dot(up)) > 0.999) up = Imath::V3d(0, 0, -1);  // looking straight down or up
    Imath::V3d right = up.cross(back).normalized();
    Imath::V3d true_up = back.cross(right);
    return Imath::M44d(right.x, right.y, right.z, 0,        //
                       true_up.x, true_up.y, true_up.z, 0,  //
                       back.x, back.y, back.z, 0,           //
                       eye.x, eye.y, eye.z, 1);
}

RenderCamera frame_bounds(const Imath::Box3d& bounds, int width, int height, double fov) {
    RenderCamera cam;
    cam.width = width;
    cam.height = height;
    cam.fov = fov;
    Imath::Box3d box = bounds;
    if (box.isEmpty()) box = Imath::Box3d(Imath::V3d(-50, 0, -50), Imath::V3d(50, 100, 50));  // nothing to see: a 1 m cube
    const Imath::V3d center = box.center();
    const double azimuth = 45 * M_PI / 180, elevation = 30 * M_PI / 180;
    const Imath::V3d back(std::cos(elevation) * std::sin(azimuth), std::sin(elevation),
                          std::cos(elevation) * std::cos(azimuth));
    const Imath::M44d frame = look_at(center + back, center);
    const Imath::V3d right(frame[0][0], frame[0][1], frame[0][2]), up(frame[1][0], frame[1][1], frame[1][2]);
    // The nearest distance along `back` at which every corner of the box is
    // inside the view, with a 5% margin on each side: a corner at (x, y, z)
    // in the camera's axes (z towards the camera) needs D - z >= |x| / tan_h
    // and D - z >= |y| / tan_v.
    const double tan_v = std::tan(fov / 2) * 0.95, tan_h = std::tan(fov / 2) * width / height * 0.95;
    double distance = 0;
    for (int k = 0; k < 8; ++k) {
        const Imath::V3d c(k & 1 ? box.max.x : box.min.x, k & 2 ? box.max.y : box.min.y, k & 4 ? box.max.z : box.min.z);
        const Imath::V3d r = c - center;
        const double z = r.dot(back);
        distance = std::max({distance, z + std::abs(r.dot(right)) / tan_h, z + std::abs(r.dot(up)) / tan_v});
    }
    distance = std::max(distance, 1e-3);
    cam.camera_to_world = look_at(center + back * distance, center);
    return cam;
}

}  // namespace peabody
