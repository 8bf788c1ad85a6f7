// Splitting psurf faces (planar polygons of up to 256 vertices, A.4) into the
// triangles Embree traces.
//
// A convex face is split as a fan from its first vertex. Any other face is
// split by ear clipping in its own plane (O(n^2), fine for n <= 256), which
// handles every simple polygon, concave ones included. Triangles keep the
// face's vertex order, so they face the way the face does (right-hand rule,
// A.4.5). Zero-area triangles (collinear vertices) are dropped.
#pragma once

#include <Imath/ImathVec.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace peabody {

using Triangle = std::array<uint32_t, 3>;  // indices into the polygon's vertices

// The polygon's normal by Newell's method, not normalised: its length is twice
// the polygon's area, zero for a degenerate polygon. Robust for concave and
// slightly non-planar polygons, unlike the cross product of two edges.
Imath::V3d newell_normal(std::span<const Imath::V3d> polygon);

bool polygon_is_convex(std::span<const Imath::V3d> polygon, const Imath::V3d& normal);

// Appends the triangles of `polygon` to `out`; returns how many were added.
size_t triangulate_polygon(std::span<const Imath::V3d> polygon, std::vector<Triangle>& out);

}  // namespace peabody
