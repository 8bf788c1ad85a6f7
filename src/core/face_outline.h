// The outline of one psurf face seen in its own plane: its normal, its
// corners projected onto that plane, and whether the outline crosses itself.
// Shared by the psurf checks (which warn about such faces) and the renderer's
// triangulation (which must keep inside them).
#pragma once

#include <Imath/ImathVec.h>

#include <cstddef>
#include <span>
#include <vector>

namespace peabody {

// The polygon's normal by Newell's method, not normalised: its length is twice
// the polygon's area, zero for a degenerate polygon. Robust for concave and
// slightly non-planar polygons, unlike the cross product of two edges.
Imath::V3d newell_normal(std::span<const Imath::V3d> polygon);

// 2D coordinates of the polygon in the plane `normal` is perpendicular to,
// seen from the side the normal points to, so a polygon whose normal this is
// winds counter-clockwise. (The axis the normal is largest along is dropped.)
std::vector<Imath::V2d> project_to_plane(std::span<const Imath::V3d> polygon, const Imath::V3d& normal);
// The same into `out` (replacing what it held), for callers that project
// many polygons and reuse one buffer.
void project_to_plane(std::span<const Imath::V3d> polygon, const Imath::V3d& normal, std::vector<Imath::V2d>& out);

// Twice the signed area of triangle o, a, b: positive when it turns left.
inline double cross2(const Imath::V2d& o, const Imath::V2d& a, const Imath::V2d& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

// Whether segments a-b and c-d cross at a point inside both (each pair of
// ends strictly on opposite sides of the other's line). Segments that only
// touch, at an end or along a common line, do not cross.
bool segments_cross(const Imath::V2d& a, const Imath::V2d& b, const Imath::V2d& c, const Imath::V2d& d);

// Two edges of a closed outline that cross: edge i runs from corner i to
// corner i + 1 (the last back to corner 0), first_edge < second_edge.
struct OutlineCrossing {
    size_t first_edge, second_edge;
    Imath::V2d at;  // where they cross
};

// A face whose outline crosses itself more often than this is not drawn
// (render/triangulate.h): real faces that do cross themselves (a quad with
// two corners swapped, a star drawn in one stroke) cross a few times, and
// filling a face costs time and triangles that grow with its crossings.
constexpr size_t kMaxOutlineCrossings = 256;

// The crossings of the closed outline with itself, ordered by their edges,
// at most `limit` + 1 of them (one more than `limit` says there are more).
// Edges that only touch (a node listed twice, as a face with a slit into a
// hole lists it) do not cross. O(n^2) for n corners.
std::vector<OutlineCrossing> outline_crossings(std::span<const Imath::V2d> outline,
                                               size_t limit = kMaxOutlineCrossings);

// How many times the closed outline winds counter-clockwise around `q`
// (negative for clockwise); zero outside it.
int winding_number(std::span<const Imath::V2d> outline, const Imath::V2d& q);

}  // namespace peabody
