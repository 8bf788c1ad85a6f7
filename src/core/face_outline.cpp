#include "core/face_outline.h"

#include <algorithm>
#include <cmath>

namespace peabody {

Imath::V3d newell_normal(std::span<const Imath::V3d> polygon) {
    Imath::V3d n(0, 0, 0);
    const size_t count = polygon.size();
    for (size_t i = 0; i < count; ++i) {
        const Imath::V3d& p = polygon[i];
        const Imath::V3d& q = polygon[(i + 1) % count];
        n.x += (p.y - q.y) * (p.z + q.z);
        n.y += (p.z - q.z) * (p.x + q.x);
        n.z += (p.x - q.x) * (p.y + q.y);
    }
    return n;
}

std::vector<Imath::V2d> project_to_plane(std::span<const Imath::V3d> polygon, const Imath::V3d& normal) {
    std::vector<Imath::V2d> pts;
    project_to_plane(polygon, normal, pts);
    return pts;
}

void project_to_plane(std::span<const Imath::V3d> polygon, const Imath::V3d& normal, std::vector<Imath::V2d>& pts) {
    // Drop the axis the normal is largest along; keep the projection's
    // handedness by swapping the two remaining axes when that axis is negative.
    const Imath::V3d a(std::abs(normal.x), std::abs(normal.y), std::abs(normal.z));
    const int drop = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    int u = (drop + 1) % 3, v = (drop + 2) % 3;
    if (normal[drop] < 0) std::swap(u, v);
    pts.clear();
    pts.reserve(polygon.size());
    for (const Imath::V3d& p : polygon) pts.emplace_back(p[u], p[v]);
}

bool segments_cross(const Imath::V2d& a, const Imath::V2d& b, const Imath::V2d& c, const Imath::V2d& d) {
    const double c_side = cross2(a, b, c), d_side = cross2(a, b, d);
    const double a_side = cross2(c, d, a), b_side = cross2(c, d, b);
    return ((c_side > 0 && d_side < 0) || (c_side < 0 && d_side > 0)) &&
           ((a_side > 0 && b_side < 0) || (a_side < 0 && b_side > 0));
}

std::vector<OutlineCrossing> outline_crossings(std::span<const Imath::V2d> outline, size_t limit) {
    std::vector<OutlineCrossing> found;
    const size_t n = outline.size();
    if (n < 4) return found;  // a triangle's edges meet only at its corners
    for (size_t i = 0; i < n; ++i) {
        const Imath::V2d& a = outline[i];
        const Imath::V2d& b = outline[(i + 1) % n];
        // Neighbouring edges share a corner, so they can only touch there
        // (or overlap, which is not a crossing either).
        for (size_t j = i + 2; j < n; ++j) {
            if (i == 0 && j == n - 1) continue;
            const Imath::V2d& c = outline[j];
            const Imath::V2d& d = outline[(j + 1) % n];
            if (!segments_cross(a, b, c, d)) continue;
            const double ta = cross2(c, d, a), tb = cross2(c, d, b);  // opposite signs
            found.push_back({i, j, a + (b - a) * (ta / (ta - tb))});
            if (found.size() > limit) return found;
        }
    }
    return found;
}

int winding_number(std::span<const Imath::V2d> outline, const Imath::V2d& q) {
    int w = 0;
    const size_t n = outline.size();
    for (size_t i = 0; i < n; ++i) {
        const Imath::V2d& a = outline[i];
        const Imath::V2d& b = outline[(i + 1) % n];
        const double side = cross2(a, b, q);
        if (a.y <= q.y && b.y > q.y && side > 0) ++w;
        if (a.y > q.y && b.y <= q.y && side < 0) --w;
    }
    return w;
}

}  // namespace peabody
