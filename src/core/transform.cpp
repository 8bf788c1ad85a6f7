#include "core/transform.h"

#include <algorithm>
#include <cmath>

#include "core/units.h"

namespace peabody {

// Written out rather than taken from Imath's Euler helpers so the sign
// convention is exactly the one docs/conventions.md "Transforms" writes out:
// Rx(a) rows are [1 0 0; 0 cos sin; 0 -sin cos] and so on.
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

XyzTrans decompose_xyz_trans(const Transform& m) {
    // xyz(a,b,c) = Rz(c) Ry(b) Rx(a) has, in rows (cX = cos X, sX = sin X),
    //   [ cc cb   sc ca + cc sb sa   sc sa - cc sb ca ]
    //   [-sc cb   cc ca - sc sb sa   cc sa + sc sb ca ]
    //   [ sb      -cb sa             cb ca            ]
    // so c comes from the first column (m00, m10) = cb (cc, -sc) and b from
    // m20 = sb against cb = |(m00, m10)| >= 0. The second row of Rz(-c) M is (0, ca, sa) whatever
    // b is: a from it stays exact even near gimbal lock, where a and c taken
    // each from its own entries would disagree.
    XyzTrans d;
    const double cb = std::hypot(m[0][0], m[1][0]);
    // Below this the first column is rounding noise (cos 90deg is 6e-17):
    // gimbal lock, where c = 0 is chosen. The rotation it gives differs from
    // m by at most about this much.
    constexpr double kLocked = 1e-12;
    d.c = cb < kLocked ? 0.0 : std::atan2(-m[1][0], m[0][0]);
    const double cc = std::cos(d.c), sc = std::sin(d.c);
    d.b = std::atan2(m[2][0], cb);
    d.a = std::atan2(sc * m[0][2] + cc * m[1][2], sc * m[0][1] + cc * m[1][1]);
    // -0 reads as 0; pi and -pi are the same rotation, written as pi.
    for (double* angle : {&d.a, &d.b, &d.c}) {
        if (*angle == 0) *angle = 0;
        if (*angle == -kPi) *angle = kPi;
    }
    d.translation = Imath::V3d(m[3][0], m[3][1], m[3][2]);
    return d;
}

double rigid_error(const Transform& m, const XyzTrans& d) {
    const Transform w = xyz(d.a, d.b, d.c) * translate(d.translation.x, d.translation.y, d.translation.z);
    double worst = 0;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) worst = std::max(worst, std::abs(m[r][c] - w[r][c]));
    return worst;
}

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
