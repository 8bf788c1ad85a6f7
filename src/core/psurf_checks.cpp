#include "core/psurf_checks.h"

#include "core/face_outline.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace peabody {

namespace {

// One traversal of an edge by a face, filed under the edge's lower node.
struct EdgeUse {
    uint32_t other;  // the edge's higher node
    uint32_t face;
    bool forward;  // the face walks lower -> higher
};

bool use_less(const EdgeUse& a, const EdgeUse& b) {
    return a.other != b.other ? a.other < b.other : a.face < b.face;
}

// A rule broken at one edge, with the faces to name (0-based here).
struct Violation {
    uint32_t from, to;  // the edge as the named faces walk it (rule 2), or lower-higher
    // The walk before the one that breaks the rule, and that one: its face
    // is where the warning points (equal when one face walks the edge twice).
    uint32_t first_face, second_face;
    std::vector<uint32_t> faces;  // rule 1: every face on the edge, each once, in order
    size_t walks = 0;             // rule 1: how many times the faces walk it
};

// Reports the violation whose faces come earliest in the file first: that is
// where a reader going down the file meets the problem.
bool earlier(const Violation& a, const Violation& b) {
    if (a.second_face != b.second_face) return a.second_face < b.second_face;
    if (a.first_face != b.first_face) return a.first_face < b.first_face;
    return a.from != b.from ? a.from < b.from : a.to < b.to;  // a total order: the message is deterministic
}

constexpr size_t kFacesShown = 4;

// "faces 2, 5 and 9", or "faces 2, 5, 9, 11 and 3 more" when `total` exceeds
// the faces given, or "face 2" (0-based in, 1-based out).
std::string face_list(const std::vector<uint32_t>& faces, size_t total) {
    std::string out = total == 1 ? "face " : "faces ";
    size_t shown = std::min(faces.size(), kFacesShown);
    for (size_t i = 0; i < shown; ++i) {
        if (i > 0) out += (i + 1 == shown && total <= shown) ? " and " : ", ";
        out += std::to_string(faces[i] + 1);
    }
    if (total > shown) out += fmt::format(" and {} more", total - shown);
    return out;
}

// Faces that break one rule: the first few, to name, and how many in all.
struct NamedFaces {
    std::vector<uint32_t> first;
    size_t count = 0;
    void add(uint32_t face) {
        if (first.size() < kFacesShown) first.push_back(face);
        ++count;
    }
};

std::string more_edges(size_t total, size_t shown) {
    if (total <= shown) return {};
    size_t more = total - shown;
    return fmt::format(" (and {} more edge{})", more, more == 1 ? "" : "s");
}

// Zero when the polygon's vector area vanishes relative to its size: all
// vertices on one line, or repeated so the polygon encloses nothing.
bool zero_area(const Psurf& psurf, uint32_t begin, uint32_t end) {
    const Imath::V3d& p0 = psurf.nodes[psurf.face_vertices[begin]];
    Imath::V3d area(0.0, 0.0, 0.0);
    double scale = 0.0;
    // Relative to the first vertex, so coordinates far from the origin do not
    // cancel the way the textbook Newell sum does.
    Imath::V3d prev = psurf.nodes[psurf.face_vertices[begin + 1]] - p0;
    scale = prev.length2();
    for (uint32_t i = begin + 2; i < end; ++i) {
        Imath::V3d cur = psurf.nodes[psurf.face_vertices[i]] - p0;
        area += prev.cross(cur);
        scale = std::max(scale, cur.length2());
        prev = cur;
    }
    // Decimal coordinates of collinear points leave a residue of a few ulps
    // of `scale`; a real face, however thin, is far above 1e-10 of it.
    constexpr double kRelative = 1e-10;
    return area.length() <= kRelative * scale;
}

}  // namespace

void check_psurf_orientation(const Psurf& psurf, SourceLoc where, DiagnosticSink& sink) {
    check_psurf_orientation(
        psurf,
        [&](uint32_t, std::string message) { return DiagnosticSink::make(Severity::Warning, where, {}, std::move(message)); },
        sink);
}

void check_psurf_orientation(const Psurf& psurf, const FaceWarning& warning, DiagnosticSink& sink) {
    const size_t node_count = psurf.nodes.size();
    const size_t face_count = psurf.face_count();
    const std::vector<uint32_t>& verts = psurf.face_vertices;

    // Calls fn(a, b, face) for each edge a->b of each rendered face, skipping
    // the zero-length edges of repeated consecutive vertices.
    auto for_each_edge = [&](auto&& fn) {
        for (size_t f = 0; f < face_count; ++f) {
            uint32_t begin = psurf.face_start[f], end = psurf.face_start[f + 1];
            if (end - begin < 3) continue;
            uint32_t prev = verts[end - 1];
            for (uint32_t i = begin; i < end; ++i) {
                uint32_t cur = verts[i];
                if (prev != cur && prev < node_count && cur < node_count) fn(prev, cur, static_cast<uint32_t>(f));
                prev = cur;
            }
        }
    };

    // Edges grouped by their lower node with a counting sort (two linear
    // passes), then sorted within each node's few edges: far cheaper than one
    // global sort or a map on a million faces.
    std::vector<uint32_t> bucket(node_count + 1, 0);
    for_each_edge([&](uint32_t a, uint32_t b, uint32_t) { ++bucket[std::min(a, b) + 1]; });
    for (size_t n = 0; n < node_count; ++n) bucket[n + 1] += bucket[n];
    std::vector<EdgeUse> uses(bucket[node_count]);
    {
        std::vector<uint32_t> fill(bucket.begin(), bucket.end() - 1);
        for_each_edge([&](uint32_t a, uint32_t b, uint32_t f) {
            uint32_t lo = std::min(a, b);
            uses[fill[lo]++] = EdgeUse{std::max(a, b), f, a < b};
        });
    }

    std::vector<Violation> shared;    // rule 1: more than two faces on an edge
    std::vector<Violation> same_dir;  // rule 2: two faces walk an edge the same way
    for (size_t n = 0; n < node_count; ++n) {
        // A node with fewer than two edges has no pair to compare; skipping
        // it also keeps pointer arithmetic off an empty array's null data()
        // (UBSan, found by fuzzing: fuzz/regressions/*/orientation_check_*).
        if (bucket[n + 1] - bucket[n] < 2) continue;
        EdgeUse* first = uses.data() + bucket[n];
        EdgeUse* last = uses.data() + bucket[n + 1];
        if (last - first <= 16) {
            for (EdgeUse* i = first + 1; i < last; ++i)
                for (EdgeUse* j = i; j > first && use_less(*j, j[-1]); --j) std::swap(*j, j[-1]);
        } else {
            std::sort(first, last, use_less);  // a hub node, e.g. the centre of a fan
        }
        for (EdgeUse* g = first; g < last;) {
            EdgeUse* e = g + 1;
            while (e < last && e->other == g->other) ++e;
            size_t count = static_cast<size_t>(e - g);
            const auto lo = static_cast<uint32_t>(n);
            if (count > 2) {
                // Sorted by face: g[2] is the third walk, the one too many.
                Violation v{lo, g->other, g[1].face, g[2].face, {}, count};
                for (EdgeUse* u = g; u < e; ++u)
                    if (v.faces.empty() || v.faces.back() != u->face) v.faces.push_back(u->face);
                shared.push_back(std::move(v));
            } else if (count == 2 && g[0].forward == g[1].forward) {
                // An over-shared edge is reported by rule 1 only: its
                // orientation means nothing until it has two faces.
                uint32_t from = g[0].forward ? lo : g->other;
                uint32_t to = g[0].forward ? g->other : lo;
                same_dir.push_back(Violation{from, to, g[0].face, g[1].face, {}, 2});
            }
            g = e;
        }
    }

    constexpr size_t kEdgesShown = 3;
    if (!same_dir.empty()) {
        size_t shown = std::min(same_dir.size(), kEdgesShown);
        std::partial_sort(same_dir.begin(), same_dir.begin() + static_cast<ptrdiff_t>(shown), same_dir.end(), earlier);
        std::string message;
        bool pairs = false;  // some edge shown is walked by two faces, not one face twice
        for (size_t i = 0; i < shown; ++i) {
            const Violation& v = same_dir[i];
            const bool one_face = v.first_face == v.second_face;
            pairs |= !one_face;
            if (one_face)
                message += i == 0 ? fmt::format("edge {}-{} is walked twice in the same direction by face {}",
                                                v.from + 1, v.to + 1, v.first_face + 1)
                                  : fmt::format(", edge {}-{} twice by face {}", v.from + 1, v.to + 1, v.first_face + 1);
            else
                message += i == 0 ? fmt::format("edge {}-{} is used in the same direction by faces {} and {}",
                                                v.from + 1, v.to + 1, v.first_face + 1, v.second_face + 1)
                                  : fmt::format(", edge {}-{} by faces {} and {}", v.from + 1, v.to + 1,
                                                v.first_face + 1, v.second_face + 1);
        }
        message += more_edges(same_dir.size(), shown);
        message += pairs ? "; faces must be oriented consistently (A.4.5), so one of each pair is likely flipped"
                         : "; a face that walks an edge twice the same way crosses itself (A.4.5)";
        sink.add(warning(same_dir[0].second_face, std::move(message)));
    }
    if (!shared.empty()) {
        size_t shown = std::min(shared.size(), kEdgesShown);
        std::partial_sort(shared.begin(), shared.begin() + static_cast<ptrdiff_t>(shown), shared.end(), earlier);
        std::string message;
        bool walked_again = false;  // some edge shown is in two faces or fewer, one walking it twice
        for (size_t i = 0; i < shown; ++i) {
            const Violation& v = shared[i];
            const std::string faces = face_list(v.faces, v.faces.size());
            if (v.faces.size() > 2) {
                message += i == 0 ? fmt::format("edge {}-{} is used by more than two faces ({})", v.from + 1, v.to + 1,
                                                faces)
                                  : fmt::format(", edge {}-{} ({})", v.from + 1, v.to + 1, faces);
            } else {
                walked_again = true;
                message += i == 0 ? fmt::format("edge {}-{} is walked {} times, by {}", v.from + 1, v.to + 1, v.walks,
                                                faces)
                                  : fmt::format(", edge {}-{} (walked {} times, by {})", v.from + 1, v.to + 1, v.walks,
                                                faces);
            }
        }
        message += more_edges(shared.size(), shown);
        message += walked_again ? "; an edge should be in at most two faces and walked at most twice (A.4.5)"
                                : "; an edge should be in at most two faces (A.4.5)";
        sink.add(warning(shared[0].second_face, std::move(message)));
    }

    // One pass over the faces for the two rules that look at a face's shape:
    // no area, and (for a face with area) an outline that crosses itself.
    // The first crossing of the first face is named so that the user can
    // find it; faces beyond the crossings the renderer fills are named
    // apart, since they are not drawn at all.
    NamedFaces flat, crossed, tangled;
    std::string first_crossing;
    std::vector<Imath::V3d> polygon;
    for (size_t f = 0; f < face_count; ++f) {
        uint32_t begin = psurf.face_start[f], end = psurf.face_start[f + 1];
        if (end - begin < 3) continue;
        bool in_range = true;
        for (uint32_t i = begin; i < end; ++i) in_range &= verts[i] < node_count;
        if (!in_range) continue;
        if (zero_area(psurf, begin, end)) {
            flat.add(static_cast<uint32_t>(f));
            continue;
        }
        if (end - begin < 4) continue;  // a triangle's edges meet only at its corners
        polygon.clear();
        for (uint32_t i = begin; i < end; ++i) polygon.push_back(psurf.nodes[verts[i]]);
        const std::vector<OutlineCrossing> crossings =
            outline_crossings(project_to_plane(polygon, newell_normal(polygon)));
        if (crossings.empty()) continue;
        if (crossings.size() > kMaxOutlineCrossings) {
            tangled.add(static_cast<uint32_t>(f));
            continue;
        }
        if (crossed.count == 0) {
            const uint32_t k = end - begin;
            auto node = [&](size_t corner) { return verts[begin + corner % k] + 1; };
            const OutlineCrossing& c = crossings[0];
            first_crossing = fmt::format("edges {}-{} and {}-{} cross", node(c.first_edge), node(c.first_edge + 1),
                                         node(c.second_edge), node(c.second_edge + 1));
        }
        crossed.add(static_cast<uint32_t>(f));
    }
    // Why a face has no area: its corners on one line or repeated, or, as in
    // a bow tie of two equal lobes, parts turning opposite ways.
    constexpr const char* kNoArea = "collinear or repeated vertices, or parts turning opposite ways whose areas cancel";
    if (flat.count == 1) {
        sink.add(warning(flat.first[0], fmt::format("face {} has zero area ({}); its normal is undefined",
                                                    flat.first[0] + 1, kNoArea)));
    } else if (flat.count > 1) {
        sink.add(warning(flat.first[0], fmt::format("{} faces have zero area ({}): {}; their normals are undefined",
                                                    flat.count, kNoArea, face_list(flat.first, flat.count))));
    }
    if (crossed.count == 1) {
        sink.add(warning(crossed.first[0], fmt::format("the outline of face {} crosses itself ({}); a face should be a "
                                                       "simple polygon: it is drawn filled where its outline winds "
                                                       "around, as with the nonzero rule",
                                                       crossed.first[0] + 1, first_crossing)));
    } else if (crossed.count > 1) {
        sink.add(warning(crossed.first[0],
                         fmt::format("{} faces have outlines that cross themselves: {} (in face {}, {}); a face should "
                                     "be a simple polygon: they are drawn filled where their outlines wind around, as "
                                     "with the nonzero rule",
                                     crossed.count, face_list(crossed.first, crossed.count), crossed.first[0] + 1,
                                     first_crossing)));
    }
    if (tangled.count > 0) {
        const bool one = tangled.count == 1;
        sink.add(warning(tangled.first[0], fmt::format("the outline{} of {} cross{} {} more than {} times; a face "
                                                       "should be a simple polygon, and such a face is not drawn",
                                                       one ? "" : "s", face_list(tangled.first, tangled.count),
                                                       one ? "es" : "", one ? "itself" : "themselves",
                                                       kMaxOutlineCrossings)));
    }
}

}  // namespace peabody
