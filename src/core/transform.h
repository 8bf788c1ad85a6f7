// Homogeneous transforms in the peabody convention (A.2.3.1, docs/conventions.md
// "Transforms").
//
// Row vectors with the translation in the bottom row: a point p maps to p*M,
// and `A * B` applies A, then B about the fixed axes, exactly Imath's M44d.
#pragma once

#include <Imath/ImathMatrix.h>
#include <Imath/ImathVec.h>

namespace peabody {

using Transform = Imath::M44d;

// Rotation by `radians` about the x, y or z axis (right-handed).
Transform rotate_x(double radians);
Transform rotate_y(double radians);
Transform rotate_z(double radians);
// Rotation about a coordinate axis given as 0,1,2 with sign +1 or -1.
Transform rotate_axis(int axis, int sign, double radians);
Transform translate(double x, double y, double z);

// xyz(a,b,c): a about x, then b about the rotated y, then c about the rotated
// z; as matrices Rz(c) * Ry(b) * Rx(a).
Transform xyz(double a, double b, double c);

// A transform as Jack writes it (A.2.3.1): the rotation part, then the
// translation part, `xyz(a, b, c) * trans(x, y, z)`.
struct XyzTrans {
    double a = 0, b = 0, c = 0;  // radians: a in (-pi, pi], b in [-pi/2, pi/2], c in (-pi, pi]
    Imath::V3d translation;
};

// Angles and translation with xyz(a,b,c) * translate(t) == m for a rigid m
// (up to rounding). At gimbal lock (b = +-90deg, where only a + c or a - c
// is fixed) c is 0. Of a matrix that is not a rotation and a translation
// the rotation part is only an approximation; rigid_error says how far.
XyzTrans decompose_xyz_trans(const Transform& m);
// The largest difference between an entry of m and of the transform `d` writes.
double rigid_error(const Transform& m, const XyzTrans& d);

// t^n for whole n (negative n: powers of the inverse). Returns false when t
// is singular and n < 0.
bool transform_power(const Transform& t, long n, Transform* out);

Imath::V3d transform_point(const Transform& t, const Imath::V3d& p);

}  // namespace peabody
