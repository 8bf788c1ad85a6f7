#include "core/transform.h"

#include <cmath>

namespace peabody {

// Written out rather than taken from Imath's Euler helpers so the sign
// convention is exactly the one NOTES.md fixes: Rx(a) rows are
// [1 0 0; 0 cos sin; 0 -sin cos] and so on.
Transform rotate_x(double a) {
    double c = std::cos(a), s = std::sin(a);
    return Transform(1, 0, 0, 0,  0, c, s, 0,  0, -s, c, 0,  0, 0, 0, 1);
}
Transform rotate_y(double a) {
    double c = std::cos(a), s = std::sin(a);
    return Transform(c, 0, -s, 0,  0, 1, 0, 0,  s, 0, c, 0,  0, 0, 0, 1);
}
Transform rotate_z(double a) {
    double c = std::cos(a), s = std::sin(a);
    return Transform(c, s, 0, 0,  -s, c, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1);
}

Transform rotate_axis(int axis, int sign, double radians) {
    double a = sign < 0 ? -radians : radians;
    switch (axis) {
        case 0: return rotate_x(a);
        case 1: return rotate_y(a);
        default: return rotate_z(a);
    }
}

Transform translate(double x, double y, double z) {
    return Transform(1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  x, y, z, 1);
}

Transform xyz(double a, double b, double c) { return rotate_z(c) * rotate_y(b) * rotate_x(a); }

bool transform_power(const Transform& t, long n, Transform* out) {
    Transform base = t;
    if (n < 0) {
        // gjInverse reports singularity through an exception only when asked;
        // check the determinant ourselves so hostile input cannot throw.
        if (std::abs(t.determinant()) < 1e-300) return false;
        base = t.gjInverse();
        n = -n;
    }
    Transform result;  // identity
    // Square-and-multiply keeps t^1000000 cheap.
    while (n > 0) {
        if (n & 1) result = result * base;
        base = base * base;
        n >>= 1;
    }
    *out = result;
    return true;
}

Imath::V3d transform_point(const Transform& t, const Imath::V3d& p) {
    Imath::V3d out;
    t.multVecMatrix(p, out);
    return out;
}

}  // namespace peabody
