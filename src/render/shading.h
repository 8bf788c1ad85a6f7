// Jack's Phong shading, ray-traced (docs/conventions.md "Shading"):
//
//   for each light l:  visible(l) * color_l * (kd max(0, N.L) + ks max(0, R.V)^glossiness)
//                      + ka * ambient_l       (visible or not)
//
// L points to the light, V to the eye, R is L mirrored about N. A light is
// visible from the front side of a face only, and only when no geometry but
// its own segment lies between. The back side of a face gets ambient only.
// Node-coloured psurfs ignore lights and show their interpolated colours.
#pragma once

#include <Imath/ImathVec.h>

#include <algorithm>
#include <cmath>

#include "core/scene.h"

namespace peabody {

enum class Falloff {
    None,           // Jack's lights: the same irradiance at any distance
    InverseSquare,  // physical: a light's colour is what it gives at 1 m (100 cm)
};

inline double falloff_scale(Falloff f, double distance_cm) {
    if (f == Falloff::None) return 1;
    const double d = std::max(distance_cm, 1e-3);
    return (100.0 / d) * (100.0 / d);
}

inline Imath::V3d mul(const Imath::V3d& a, const Imath::V3d& b) { return Imath::V3d(a.x * b.x, a.y * b.y, a.z * b.z); }

// The direct term of one visible light. `n` is the unit shading normal,
// `to_light` and `to_eye` unit vectors from the point.
inline Imath::V3d phong_direct(const Material& m, const Imath::V3d& n, const Imath::V3d& to_light,
                               const Imath::V3d& to_eye, const Imath::V3d& light_color) {
    const double n_dot_l = n.dot(to_light);
    if (n_dot_l <= 0) return Imath::V3d(0, 0, 0);
    Imath::V3d c = m.diffuse * n_dot_l;
    if (m.specular != Imath::V3d(0, 0, 0)) {
        const Imath::V3d r = n * (2 * n_dot_l) - to_light;
        // R and V are unit vectors, so R.V is at most 1, but rounding can
        // put it a few ulps above, where a huge glossiness would make the
        // highlight infinite.
        const double r_dot_v = std::min(r.dot(to_eye), 1.0);
        if (r_dot_v > 0) c += m.specular * std::pow(r_dot_v, m.glossiness);
    }
    return mul(light_color, c);
}

}  // namespace peabody
