#include "render/triangulate.h"

#include <algorithm>
#include <cmath>

namespace peabody {

namespace {

// 2D coordinates of the polygon in its own plane, with the normal pointing
// out of the page (so the polygon winds counter-clockwise).
std::vector<Imath::V2d> project_to_plane(std::span<const Imath::V3d> polygon, const Imath::V3d& normal) {
    // Drop the axis the normal is largest along; keep the projection's
    // handedness by swapping the two remaining axes when that axis is negative.
    const Imath::V3d a(std::abs(normal.x), std::abs(normal.y), std::abs(normal.z));
    int drop = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    int u = (drop + 1) % 3, v = (drop + 2) % 3;
    if (normal[drop] < 0) std::swap(u, v);
    std::vector<Imath::V2d> pts;
    pts.reserve(polygon.size());
    for (const Imath::V3d& p : polygon) pts.emplace_back(p[u], p[v]);
    return pts;
}

double cross2(const Imath::V2d& o, const Imath::V2d& a, const Imath::V2d& b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool inside_triangle(const Imath::V2d& p, const Imath::V2d& a, const Imath::V2d& b, const Imath::V2d& c) {
    // Closed test: a vertex on the ear's border also blocks it, which keeps
    // ears from swallowing a vertex that touches their diagonal.
    return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

double area3(const Imath::V3d& a, const Imath::V3d& b, const Imath::V3d& c) { return ((b - a).cross(c - a)).length(); }

}  // namespace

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

bool polygon_is_convex(std::span<const Imath::V3d> polygon, const Imath::V3d& normal) {
    const size_t count = polygon.size();
    for (size_t i = 0; i < count; ++i) {
        const Imath::V3d& a = polygon[i];
        const Imath::V3d& b = polygon[(i + 1) % count];
        const Imath::V3d& c = polygon[(i + 2) % count];
        if ((b - a).cross(c - b).dot(normal) < 0) return false;
    }
    return true;
}

size_t triangulate_polygon(std::span<const Imath::V3d> polygon, std::vector<Triangle>& out) {
    const size_t count = polygon.size();
    if (count < 3) return 0;
    const Imath::V3d normal = newell_normal(polygon);
    const double scale = [&] {
        double s = 0;
        for (const Imath::V3d& p : polygon) s = std::max({s, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        return s;
    }();
    // Below this a triangle's area is rounding noise of the coordinates.
    const double min_area = 1e-12 * std::max(scale * scale, 1e-30);
    if (normal.length() <= min_area) return 0;
    const size_t before = out.size();
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
        if (area3(polygon[a], polygon[b], polygon[c]) > min_area) out.push_back({a, b, c});
    };

    if (polygon_is_convex(polygon, normal)) {
        for (uint32_t i = 1; i + 1 < count; ++i) emit(0, i, i + 1);
        return out.size() - before;
    }

    const std::vector<Imath::V2d> pts = project_to_plane(polygon, normal);
    std::vector<uint32_t> ring(count);
    for (uint32_t i = 0; i < count; ++i) ring[i] = i;
    while (ring.size() > 3) {
        const size_t n = ring.size();
        size_t ear = n;
        double best = -1;
        for (size_t i = 0; i < n; ++i) {
            const uint32_t a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
            const double turn = cross2(pts[a], pts[b], pts[c]);
            if (turn <= 0) continue;  // a reflex (or straight) corner is no ear
            bool blocked = false;
            for (size_t j = 0; j < n && !blocked; ++j) {
                const uint32_t p = ring[j];
                if (p == a || p == b || p == c) continue;
                if (pts[p] == pts[a] || pts[p] == pts[b] || pts[p] == pts[c]) continue;  // a repeated node
                blocked = inside_triangle(pts[p], pts[a], pts[b], pts[c]);
            }
            if (blocked) continue;
            // Of the valid ears take the first; polygons in psurfs are small
            // and the first ear keeps the result independent of rounding.
            ear = i;
            best = turn;
            break;
        }
        if (ear == n) {
            // No ear: the face is self-intersecting or not planar enough.
            // Clip the most convex corner so that the face still renders.
            for (size_t i = 0; i < n; ++i) {
                const double turn = cross2(pts[ring[(i + n - 1) % n]], pts[ring[i]], pts[ring[(i + 1) % n]]);
                if (turn > best) {
                    best = turn;
                    ear = i;
                }
            }
            if (ear == n) ear = 0;
        }
        emit(ring[(ear + n - 1) % n], ring[ear], ring[(ear + 1) % n]);
        ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(ear));
    }
    emit(ring[0], ring[1], ring[2]);
    return out.size() - before;
}

}  // namespace peabody
