// Splitting psurf faces (planar polygons of up to 256 vertices, A.4) into the
// triangles Embree traces.
//
// A convex face is split as a fan from its first vertex. Any other face is
// split by ear clipping in its own plane (O(n^2), fine for n <= 256), which
// handles every simple polygon, concave ones included. Triangles keep the
// face's vertex order, so they face the way the face does (right-hand rule,
// A.4.5). Zero-area triangles (collinear vertices) are dropped.
//
// A face whose outline crosses itself (a quad with two corners swapped, a
// star drawn in one stroke) is not a valid psurf face, and its own corners
// may not make any triangle inside it. It is filled where its outline winds
// around (the nonzero rule, as PostScript and SVG fill such a path): cut into
// horizontal slabs at its corners and crossings, in its own plane, each slab
// into trapezoids between the edges that span it, so the triangles also have
// corners on its edges (EdgePoint). All of them face the way the face's
// normal does. A face that crosses itself more than kMaxOutlineCrossings
// times is not drawn. `peabody check` warns about both (core/psurf_checks.h).
#pragma once

#include <Imath/ImathVec.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "core/face_outline.h"

namespace peabody {

// Indices into the polygon's vertices, then (from polygon.size() on) into the
// edge points of the same triangulation.
using Triangle = std::array<uint32_t, 3>;

// A point on the polygon's edge from vertex `from` to the next vertex `to`,
// the fraction `s` of the way along it (0 <= s <= 1): where a face that
// crosses itself is cut. Its position, colour and normal are those of the
// two vertices mixed in that proportion. A point where two edges cross lies
// on both: `other_*` is the second, and the point, its colour and its normal
// are the mean of the two edges' mixes, so that both edges meet it alike.
struct EdgePoint {
    uint32_t from, to;
    double s;
    bool crossing = false;
    uint32_t other_from = 0, other_to = 0;
    double other_s = 0;

    // The point's value of what `at(vertex)` gives for each vertex (a
    // position, a colour, a normal: anything that mixes linearly).
    template <class At>
    auto mix(At&& at) const {
        auto on = [&](uint32_t a, uint32_t b, double t) { return at(a) * (1 - t) + at(b) * t; };
        auto here = on(from, to, s);
        if (!crossing) return here;
        return (here + on(other_from, other_to, other_s)) * 0.5;
    }
};

// Every turn of the outline goes the normal's way and the outline does not
// cross itself (a star polygon turns one way throughout but is not convex).
bool polygon_is_convex(std::span<const Imath::V3d> polygon, const Imath::V3d& normal);

// Appends the triangles of `polygon` to `out` and returns how many were
// added; the points they use on its edges are appended to `edge_points`
// (only a face that crosses itself uses any). Index polygon.size() + k in a
// triangle is edge_points[k] of those appended by this call.
size_t triangulate_polygon(std::span<const Imath::V3d> polygon, std::vector<Triangle>& out,
                           std::vector<EdgePoint>& edge_points);
// The same for a polygon whose newell_normal is already known, with
// `projected` a buffer reused from call to call: what a whole mesh's faces
// are split with (render_mesh.cpp).
size_t triangulate_polygon(std::span<const Imath::V3d> polygon, const Imath::V3d& normal, std::vector<Triangle>& out,
                           std::vector<EdgePoint>& edge_points, std::vector<Imath::V2d>& projected);

}  // namespace peabody
