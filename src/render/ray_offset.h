// How far a shadow ray's origin is pushed off the surface it starts on: far
// enough that Embree, intersecting the ray in float with the triangle it
// starts on, never finds that triangle in front of the origin (a surface
// shadowing itself: acne, lost light), and no farther, so that the ray skips
// no thin part of the scene (light leaking through it). docs/rendering.md
// "Shadow rays" states the rule; this header derives it.
//
// Templated on the scalar so that a float path can use it as the double one
// does. Header only; needs nothing of Embree.
#pragma once

#include <cmath>

namespace peabody {

// What the offset depends on, for a hit on a triangle of an instance (a
// segment) whose transform, as row vectors, is p_world = p_local * L + t.
// "Extent" is the largest absolute coordinate (the max norm).
template <class T>
struct ShadowRayOffsetInput {
    T world_point = 0;      // extent of the hit point in the world, cm
    T local_point = 0;      // extent of the hit point in the instance's frame
    T triangle_extent = 0;  // largest |coordinate difference| of two of the triangle's corners, instance frame
    T triangle_area2 = 0;   // |(c1 - c0) x (c2 - c0)|: twice the triangle's area, instance frame
    T stretch = 1;          // at least the largest factor by which L lengthens a vector: 1 when rigid
    T inverse_stretch = 1;  // the same for L's inverse: 1 when rigid
    // How far the hit point itself may lie off the triangle's plane, world cm.
    // 0 for a point rebuilt in double from the triangle's float corners and
    // the hit's barycentric coordinates (hit_kernels.cpp): double's
    // rounding there is 2^-29 of float's. A path that rebuilds it in float
    // puts that rebuilding's error here (a few u of sum |b_i c_i|, as
    // pbrt-v4 bounds its own, then the transform's to the world).
    T point_error = 0;
    // The three corners share one coordinate exactly (x, y or z), instance
    // frame: a level floor at y = 0 there, a wall at x = 5. Embree's test
    // then decides the ray's side without rounding (2. below).
    bool in_coordinate_plane = false;
};

// An upper bound on the largest singular value of the 3x3 part of m (any
// matrix indexable as m[i][j]): the square root of the largest row sum of
// |m^T m|, since every induced norm of m^T m bounds its largest eigenvalue.
// Exact for a rotation times a uniform scale, where m^T m is s^2 times the
// identity. The singular values of m and of its transpose are the same, so
// it serves row and column vectors alike, and for L's inverse it can be
// given the normal matrix, L's inverse transposed.
template <class T, class M>
T stretch_bound(const M& m) {
    T largest = 0;
    for (int i = 0; i < 3; ++i) {
        T row = 0;
        for (int j = 0; j < 3; ++j) {
            T g = 0;  // (m^T m)[i][j]
            for (int k = 0; k < 3; ++k) g += T(m[k][i]) * T(m[k][j]);
            row += g < 0 ? -g : g;
        }
        largest = row > largest ? row : largest;
    }
    return std::sqrt(largest);
}

// The input for a hit at pl in the instance's frame (pw in the world) on its
// triangle c0 c1 c2, with the stretch bounds of the instance's transform
// (stretch_bound of its linear part and of its normal matrix, which depend
// on the instance alone: a caller works them out once per instance).
// Vectors need .x .y .z.
template <class T, class V>
ShadowRayOffsetInput<T> shadow_ray_offset_input(const V& c0, const V& c1, const V& c2, const V& pl, const V& pw,
                                                T stretch, T inverse_stretch) {
    auto abs = [](T x) { return x < 0 ? -x : x; };
    auto max3 = [](T a, T b, T c) { return a > b ? (a > c ? a : c) : (b > c ? b : c); };
    auto min3 = [](T a, T b, T c) { return a < b ? (a < c ? a : c) : (b < c ? b : c); };
    auto extent = [&](const V& p) { return max3(abs(T(p.x)), abs(T(p.y)), abs(T(p.z))); };
    auto spread = [&](T a, T b, T c) { return max3(a, b, c) - min3(a, b, c); };
    ShadowRayOffsetInput<T> in;
    in.world_point = extent(pw);
    in.local_point = extent(pl);
    in.triangle_extent =
        max3(spread(T(c0.x), T(c1.x), T(c2.x)), spread(T(c0.y), T(c1.y), T(c2.y)), spread(T(c0.z), T(c1.z), T(c2.z)));
    const T ax = T(c1.x) - T(c0.x), ay = T(c1.y) - T(c0.y), az = T(c1.z) - T(c0.z);
    const T bx = T(c2.x) - T(c0.x), by = T(c2.y) - T(c0.y), bz = T(c2.z) - T(c0.z);
    const T nx = ay * bz - az * by, ny = az * bx - ax * bz, nz = ax * by - ay * bx;
    in.triangle_area2 = std::sqrt(nx * nx + ny * ny + nz * nz);
    in.in_coordinate_plane =
        (c0.x == c1.x && c1.x == c2.x) || (c0.y == c1.y && c1.y == c2.y) || (c0.z == c1.z && c1.z == c2.z);
    in.stretch = stretch;
    in.inverse_stretch = inverse_stretch;
    return in;
}

// The same, with the stretch bounds worked out from the instance's
// transform (row vectors: rows 0 to 2 its linear part) and its normal matrix
// (that part's inverse, transposed); matrices need [i][j].
template <class T, class V, class M, class N>
ShadowRayOffsetInput<T> shadow_ray_offset_input(const V& c0, const V& c1, const V& c2, const V& pl, const V& pw,
                                                const M& object_to_world, const N& normal_matrix) {
    return shadow_ray_offset_input<T>(c0, c1, c2, pl, pw, stretch_bound<T>(object_to_world),
                                      stretch_bound<T>(normal_matrix));
}

// The offset, in cm along the face's unit geometric normal, towards the light.
//
// Derivation, to first order in u = 2^-24, float's unit roundoff (a float
// operation's result is the exact one times 1 + e, |e| <= u). Pw, Pl: the
// hit point's extents, pw, pl its distances from the two origins (at most
// sqrt3 Pw, sqrt3 Pl); s, s': stretch and inverse_stretch, k = s s' (1 when
// rigid); S: the triangle's extent; a2: twice its area; |x| a length.
//
// Embree moves the shadow ray into the instance's frame (origin O there)
// and tests it against the triangle c0 c1 c2 it starts on with its
// Pluecker test (the robust one RTC_SCENE_FLAG_ROBUST selects; Embree 3's
// kernels/geometry/triangle_intersector_pluecker.h), all in float:
//     v_i = c_i - O,  e0 = v2 - v0,  e1 = v0 - v1,  e2 = v1 - v2,
//     Ng = e0 x e1 or e1 x e2, chosen per component,
//     T = 2 v0 . Ng,  t = T / (2 Ng . D),  a hit when t >= 0.
// Exactly, Ng = N = (c1 - c0) x (c2 - c0) and T = -2 h |N|, h being O's
// distance from the triangle's plane along N: with O on the side the ray
// leaves to, T and N . D have opposite signs, t < 0, and the ray misses. It
// still does as long as h, less the error of O (1. and 3.), exceeds the
// error of T over 2 |N| (2.). In world cm along the normal (an error in the
// instance's frame counts at most s times):
//
// 1. O's error. Embree gets O from the float world origin o: o rounded to
//    float, u |o| = u pw; M's entries rounded to float, u sqrt3 s pl (its
//    linear part) and u |t| (its translation; |t| <= pw + s pl);
//    W, the float inverse of the linear part (adjugate over determinant):
//    each 2x2 minor within 4 u s^2, the determinant (a dot and a cross
//    product) within 10 u s^3, a Newton-refined reciprocal within 7 u, so W
//    within 29 u k^3 s' of L's inverse, and 29 u k^4 s pl; W's
//    translation -t W and O = o W + that, 3 multiply-adds a coordinate
//    each, within 3 u of the sum of the terms' sizes: 3 sqrt3 u k |t| and
//    3 u (sqrt3 k pw + k |t|). Summed:
//        u (2 + 13.4 k) pw + u (2.8 + 8.2 k + 29 k^4) s pl
//    <= 27 u k Pw + 70 u k^4 s Pl.
//
// 2. T's error. The hit point lies on the triangle, so the v_i's
//    coordinates are at most A = S + |O - hit point| in size: S plus s'
//    times the offset and O's error, A = S + 2 s' times the bound of 1.
//    (the offset's share from 2. adds a relative u (7 + 48 S^2 / a2): second
//    order). Then v_i is off by u A a coordinate; an edge is at most S and
//    off by 2 u A + u S; a component of Ng by 4 u S^2 (rounding two products
//    of edges and their difference) plus 4 S (2 u A + u S) (the edges'
//    errors); so v0 . Ng by 24 u A S (S + A), and by sqrt3 u A |N| (v0's
//    error) and 3 sqrt3 u A |N| (the dot product's rounding) more. So
//        h must exceed u (7 A + 24 A S (S + A) / a2), counted s times.
//    For a right triangle of legs S (half a square), S^2 / a2 = 1 and
//    A ~ S: 55 u S, 0.0066 cm for a floor 20 m across. It grows with the
//    triangle's size wherever the hit point is: an offset of a few ulps of
//    the hit point alone is too small near the origin of a large surface.
//    And it grows as a sliver thins (S^2 / a2): Embree's normal of a
//    sliver is uncertain by u S^2 / a2 radians. None of it applies to a
//    triangle in a coordinate plane of its frame, y = c say: every v_i.y is
//    the one float c - O.y, of the exact sign, the edges' y are exactly 0,
//    so are Ng's x and z, T is v0.y Ng.y rounded once, and T and den share
//    Ng.y's sign whatever its error: t has its exact sign.
//
// 3. point_error, the hit point's own distance from the plane.
//
// 4. The offset is at least what peabody used before, 1e-5 of the largest
//    of 1 cm, Pw and Pl (168 u of the larger extent: more than the 97 u
//    1. needs in a rigid frame), so that what it rendered right before, it
//    renders the same; only where 1. to 3. need more does the offset grow.
//
// Not covered: a neighbouring triangle of the same flat surface much larger
// than the hit one (the ray may meet it, and its error is larger); Embree's
// N . D changing sign, which needs the light within about 48 u S^2 / a2
// radians of the plane, where N.L is as small; and a face whose triangles
// are not in one plane (the face normal the offset follows tilts from the
// triangle's, and h shrinks by the cosine).
template <class T>
T shadow_ray_offset(const ShadowRayOffsetInput<T>& in) {
    const T u = T(1) / T(16777216);  // 2^-24
    const T s = in.stretch, k = in.stretch * in.inverse_stretch;
    const T frame = u * (T(27) * k * in.world_point + T(70) * k * k * k * k * s * in.local_point) + in.point_error;
    const T S = in.triangle_extent;
    const T A = S + T(2) * in.inverse_stretch * frame;
    const T plane = in.triangle_area2 > 0 && !in.in_coordinate_plane
                        ? u * (T(7) * A + T(24) * A * S * (S + A) / in.triangle_area2)
                        : T(0);
    const T largest = in.world_point > in.local_point ? in.world_point : in.local_point;
    const T before = T(1e-5) * (largest > T(1) ? largest : T(1));  // 4.
    const T bound = frame + s * plane;
    return bound > before ? bound : before;
}

}  // namespace peabody
