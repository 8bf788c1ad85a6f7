#include "render/triangulate.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace peabody {

namespace {

bool inside_triangle(const Imath::V2d& p, const Imath::V2d& a, const Imath::V2d& b, const Imath::V2d& c) {
    // Closed test: a vertex on the ear's border also blocks it, which keeps
    // ears from swallowing a vertex that touches their diagonal.
    return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

// No corner turns against `normal` (a star polygon passes this too).
bool turns_one_way(std::span<const Imath::V3d> polygon, const Imath::V3d& normal) {
    const size_t count = polygon.size();
    for (size_t i = 0; i < count; ++i) {
        const Imath::V3d& a = polygon[i];
        const Imath::V3d& b = polygon[(i + 1) % count];
        const Imath::V3d& c = polygon[(i + 2) % count];
        if ((b - a).cross(c - b).dot(normal) < 0) return false;
    }
    return true;
}

double area3(const Imath::V3d& a, const Imath::V3d& b, const Imath::V3d& c) { return ((b - a).cross(c - a)).length(); }

// Ear clipping of a simple outline `pts` (counter-clockwise), calling
// emit(a, b, c) for each ear cut off.
template <class Emit>
void clip_ears(std::span<const Imath::V2d> pts, Emit&& emit) {
    const size_t count = pts.size();
    std::vector<uint32_t> ring(count);
    for (uint32_t i = 0; i < count; ++i) ring[i] = i;
    while (ring.size() > 3) {
        const size_t n = ring.size();
        size_t ear = n;
        for (size_t i = 0; i < n && ear == n; ++i) {
            const uint32_t a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
            if (cross2(pts[a], pts[b], pts[c]) <= 0) continue;  // a reflex (or straight) corner is no ear
            bool blocked = false;
            for (size_t j = 0; j < n && !blocked; ++j) {
                const uint32_t p = ring[j];
                if (p == a || p == b || p == c) continue;
                if (pts[p] == pts[a] || pts[p] == pts[b] || pts[p] == pts[c]) continue;  // a repeated node
                blocked = inside_triangle(pts[p], pts[a], pts[b], pts[c]);
            }
            // Of the valid ears take the first; polygons in psurfs are small
            // and the first ear keeps the result independent of rounding.
            if (!blocked) ear = i;
        }
        if (ear == n) {
            // No ear, which a simple outline always has: rounding on a face
            // that is nearly degenerate. Clip the most convex corner so that
            // the face still renders.
            double best = -1;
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
}

// One edge of the outline across a slab: where it is halfway up the slab,
// and which way it runs.
struct SlabEdge {
    uint32_t edge;  // from corner `edge` to the next
    double x_middle;
    int up;  // +1 when the edge runs up the slab, -1 down
};

// The nonzero-rule fill of an outline that crosses itself (see the header),
// calling emit(a, b, c) with indices as Triangle has them; new edge points
// are appended to `edge_points`, whose first `first_point` entries belong to
// earlier faces.
template <class Emit>
void fill_by_winding(std::span<const Imath::V2d> pts, std::span<const OutlineCrossing> crossings,
                     std::vector<EdgePoint>& edge_points, Emit&& emit) {
    const size_t n = pts.size();
    const size_t first_point = edge_points.size();
    std::vector<double> levels;
    levels.reserve(n + crossings.size());
    for (const Imath::V2d& p : pts) levels.push_back(p.y);
    for (const OutlineCrossing& c : crossings) levels.push_back(c.at.y);
    std::sort(levels.begin(), levels.end());
    levels.erase(std::unique(levels.begin(), levels.end()), levels.end());

    // The triangle index of the point on `edge` at height `y`: a corner when
    // it is at one end, else an edge point, made once and shared by the
    // slabs on either side of that height, and by both edges of a crossing.
    std::map<std::pair<uint32_t, double>, uint32_t> made;
    auto fraction_along = [&](size_t edge, const Imath::V2d& at) {
        const Imath::V2d a = pts[edge], d = pts[(edge + 1) % n] - a;
        return std::clamp((at - a).dot(d) / d.dot(d), 0.0, 1.0);
    };
    for (const OutlineCrossing& c : crossings) {
        const uint32_t first = static_cast<uint32_t>(c.first_edge), second = static_cast<uint32_t>(c.second_edge);
        // Keyed by edge and height, which name one point of an edge that
        // is not horizontal; a horizontal one spans no slab, so no vertex is
        // looked up on it.
        auto horizontal = [&](uint32_t e) { return pts[e].y == pts[(e + 1) % n].y; };
        std::vector<std::pair<uint32_t, double>> keys;
        for (uint32_t e : {first, second})
            if (!horizontal(e)) keys.emplace_back(e, c.at.y);
        uint32_t index = static_cast<uint32_t>(n + edge_points.size() - first_point);
        bool shared = false;
        for (const auto& key : keys)
            if (auto known = made.find(key); known != made.end()) {
                // A third edge through a crossing already made: one vertex.
                index = known->second;
                shared = true;
            }
        for (const auto& key : keys) made.try_emplace(key, index);
        if (shared) continue;
        edge_points.push_back({first, static_cast<uint32_t>((first + 1) % n), fraction_along(first, c.at), true,
                               second, static_cast<uint32_t>((second + 1) % n), fraction_along(second, c.at)});
    }
    auto point_on = [&](uint32_t edge, double y) -> uint32_t {
        const uint32_t to = static_cast<uint32_t>((edge + 1) % n);
        const Imath::V2d &a = pts[edge], &b = pts[to];
        if (y == a.y) return edge;
        if (y == b.y) return to;
        auto [it, fresh] = made.try_emplace({edge, y}, 0);
        if (fresh) {
            it->second = static_cast<uint32_t>(n + edge_points.size() - first_point);
            edge_points.push_back({edge, to, std::clamp((y - a.y) / (b.y - a.y), 0.0, 1.0)});
        }
        return it->second;
    };

    std::vector<SlabEdge> across;
    for (size_t k = 0; k + 1 < levels.size(); ++k) {
        const double bottom = levels[k], top = levels[k + 1], middle = 0.5 * (bottom + top);
        across.clear();
        for (uint32_t e = 0; e < n; ++e) {
            const Imath::V2d &a = pts[e], &b = pts[(e + 1) % n];
            if (std::min(a.y, b.y) > bottom || std::max(a.y, b.y) < top) continue;  // horizontal ones too
            across.push_back({e, a.x + (b.x - a.x) * ((middle - a.y) / (b.y - a.y)), b.y > a.y ? 1 : -1});
        }
        // No two edges cross inside a slab (every crossing is a level), so
        // their order at its middle holds all across it.
        std::sort(across.begin(), across.end(), [](const SlabEdge& l, const SlabEdge& r) {
            return l.x_middle != r.x_middle ? l.x_middle < r.x_middle : l.edge < r.edge;
        });
        int winding = 0;
        for (size_t j = 0; j + 1 < across.size(); ++j) {
            winding += across[j].up;
            if (winding == 0) continue;
            const SlabEdge &left = across[j], &right = across[j + 1];
            const uint32_t bottom_left = point_on(left.edge, bottom), bottom_right = point_on(right.edge, bottom);
            const uint32_t top_right = point_on(right.edge, top), top_left = point_on(left.edge, top);
            // Counter-clockwise in the face's plane, so facing its normal.
            emit(bottom_left, bottom_right, top_right);
            emit(bottom_left, top_right, top_left);
        }
    }
}

}  // namespace

bool polygon_is_convex(std::span<const Imath::V3d> polygon, const Imath::V3d& normal) {
    return turns_one_way(polygon, normal) && outline_crossings(project_to_plane(polygon, normal), 0).empty();
}

size_t triangulate_polygon(std::span<const Imath::V3d> polygon, std::vector<Triangle>& out,
                           std::vector<EdgePoint>& edge_points) {
    std::vector<Imath::V2d> projected;
    return triangulate_polygon(polygon, newell_normal(polygon), out, edge_points, projected);
}

size_t triangulate_polygon(std::span<const Imath::V3d> polygon, const Imath::V3d& normal, std::vector<Triangle>& out,
                           std::vector<EdgePoint>& edge_points, std::vector<Imath::V2d>& projected) {
    const size_t count = polygon.size();
    if (count < 3) return 0;
    const double scale = [&] {
        double s = 0;
        for (const Imath::V3d& p : polygon) s = std::max({s, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
        return s;
    }();
    // Below this a triangle's area is rounding noise of the coordinates.
    const double min_area = 1e-12 * std::max(scale * scale, 1e-30);
    if (normal.length() <= min_area) return 0;
    const size_t before = out.size();
    const size_t first_point = edge_points.size();
    auto position = [&](uint32_t i) {
        if (i < count) return polygon[i];
        return edge_points[first_point + (i - count)].mix([&](uint32_t v) { return polygon[v]; });
    };
    auto emit = [&](uint32_t a, uint32_t b, uint32_t c) {
        if (area3(position(a), position(b), position(c)) > min_area) out.push_back({a, b, c});
    };

    // A triangle neither crosses itself nor has a corner to clip: it is
    // itself (as the fan and the ear clipping below would both give it).
    if (count == 3) {
        emit(0, 1, 2);
        return out.size() - before;
    }
    project_to_plane(polygon, normal, projected);
    const std::span<const Imath::V2d> pts = projected;
    const std::vector<OutlineCrossing> crossings = outline_crossings(pts);
    if (crossings.size() > kMaxOutlineCrossings) return 0;
    if (!crossings.empty()) {
        fill_by_winding(pts, crossings, edge_points, emit);
    } else if (turns_one_way(polygon, normal)) {
        for (uint32_t i = 1; i + 1 < count; ++i) emit(0, i, i + 1);
    } else {
        clip_ears(pts, emit);
    }
    return out.size() - before;
}

}  // namespace peabody
