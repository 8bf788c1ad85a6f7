#include "render/render_mesh.h"

#include "core/huge_pages.h"
#include "render/triangulate.h"

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace peabody {

namespace {

// Embree's bottom-level builds leave the oneTBB tasks that run after them
// flushing denormals to zero (FTZ and DAZ set in MXCSR), while tasks before
// any build keep them. A mesh is built in one kind of task or the other
// depending on whether the process built an Embree scene before (the
// fuzzer builds many; a second one's tiny coordinates compared as zero and
// its bounds missed nodes), so the build sets IEEE's default itself: the
// same mesh whenever it is built, and the one `peabody render` has always
// built (its meshes come first).
class DenormalsKept {
public:
#if defined(__SSE__)
    DenormalsKept() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ & ~(kFlushToZero | kDenormalsAreZero)); }
    ~DenormalsKept() { _mm_setcsr(saved_); }

private:
    static constexpr unsigned kFlushToZero = 0x8000, kDenormalsAreZero = 0x0040;
    unsigned saved_;
#endif
};

}  // namespace

RenderMesh build_render_mesh(const Psurf& psurf) {
    const DenormalsKept ieee;
    RenderMesh mesh;
    const size_t faces = psurf.face_count();
    std::vector<Imath::V3d> polygon;
    std::vector<Triangle> triangles;
    std::vector<Imath::V2d> projected;  // triangulate_polygon's buffer
    // Zeroed arrays of the mesh's size, on huge pages (core/huge_pages.h).
    auto zeroed = [](size_t n) {
        std::vector<Imath::V3d> v;
        reserve_huge(v, n);
        v.resize(n, Imath::V3d(0, 0, 0));
        return v;
    };

    // Newell's normal of every renderable face (its length twice the area);
    // zero for faces that are not.
    std::vector<Imath::V3d> face_newell = zeroed(faces);
    std::vector<Imath::V3d> node_normal = zeroed(psurf.nodes.size());
    for (size_t f = 0; f < faces; ++f) {
        if (psurf.face_degenerate(f)) continue;
        polygon.clear();
        for (uint32_t k = psurf.face_start[f]; k < psurf.face_start[f + 1]; ++k)
            polygon.push_back(psurf.nodes[psurf.face_vertices[k]]);
        const Imath::V3d n = newell_normal(polygon);
        if (n.length() == 0) continue;
        face_newell[f] = n;
        // Each smooth face counts once per node, whatever its size: the
        // average of unit normals, as Jack's Gouraud shading does, rather than
        // an area weighting that lets one big face dominate.
        if (psurf.face_smooth[f]) {
            const Imath::V3d unit = n.normalized();
            for (uint32_t k = psurf.face_start[f]; k < psurf.face_start[f + 1]; ++k)
                node_normal[psurf.face_vertices[k]] += unit;
        }
    }
    for (Imath::V3d& n : node_normal)
        if (n.length() > 0) n.normalize();

    // Faces that cross themselves are cut at points on their edges
    // (render/triangulate.h): vertices after the nodes, each mixed from the
    // nodes of its edge (of both edges, where two cross).
    // A face of n corners gives n - 2 triangles unless it crosses itself:
    // reserved up front, as growing multi-megabyte vectors costs a copy and
    // fresh pages each time.
    size_t expected = 0;
    for (size_t f = 0; f < faces; ++f)
        if (face_newell[f].length() > 0) expected += psurf.face_start[f + 1] - psurf.face_start[f] - 2;
    reserve_huge(mesh.indices, 3 * expected);
    reserve_huge(mesh.corner_normal, 3 * expected);
    reserve_huge(mesh.triangle_face, expected);
    reserve_huge(mesh.triangle_attribute, expected);
    reserve_huge(mesh.triangle_normal, expected);
    std::vector<EdgePoint> extra;  // with node numbers for the face's corners
    std::vector<EdgePoint> edge_points;
    const uint32_t node_count = static_cast<uint32_t>(psurf.nodes.size());
    auto extra_position = [&](const EdgePoint& e) { return e.mix([&](uint32_t node) { return psurf.nodes[node]; }); };
    for (size_t f = 0; f < faces; ++f) {
        const Imath::V3d& newell = face_newell[f];
        if (newell.length() == 0) continue;
        const uint32_t first = psurf.face_start[f];
        const uint32_t size = psurf.face_start[f + 1] - first;
        polygon.clear();
        for (uint32_t k = first; k < psurf.face_start[f + 1]; ++k) polygon.push_back(psurf.nodes[psurf.face_vertices[k]]);
        triangles.clear();
        edge_points.clear();
        triangulate_polygon(polygon, newell, triangles, edge_points, projected);
        const uint32_t first_extra = node_count + static_cast<uint32_t>(extra.size());
        for (EdgePoint e : edge_points) {
            for (uint32_t* corner : {&e.from, &e.to, &e.other_from, &e.other_to})
                *corner = psurf.face_vertices[first + *corner];
            extra.push_back(e);
        }
        const bool smooth = psurf.face_smooth[f];
        const Imath::V3f fn(newell.normalized());
        auto shading_normal = [&](uint32_t node) {
            if (!smooth) return fn;
            const Imath::V3d nn = node < node_count ? node_normal[node]
                                                    : extra[node - node_count].mix([&](uint32_t n) { return node_normal[n]; });
            return nn.length() > 0 ? Imath::V3f(nn.normalized()) : fn;
        };
        for (const Triangle& t : triangles) {
            for (uint32_t corner : t) {
                const uint32_t vertex = corner < size ? psurf.face_vertices[first + corner] : first_extra + (corner - size);
                mesh.indices.push_back(vertex);
                mesh.corner_normal.push_back(shading_normal(vertex));
                mesh.bounds.extendBy(vertex < node_count ? psurf.nodes[vertex] : extra_position(extra[vertex - node_count]));
            }
            mesh.triangle_face.push_back(static_cast<uint32_t>(f));
            mesh.triangle_attribute.push_back(psurf.face_attribute[f]);
            mesh.triangle_normal.push_back(fn);
        }
    }
    reserve_huge(mesh.positions, (psurf.nodes.size() + extra.size()) * 3 + 1);
    auto push_position = [&](const Imath::V3d& p) {
        mesh.positions.push_back(static_cast<float>(p.x));
        mesh.positions.push_back(static_cast<float>(p.y));
        mesh.positions.push_back(static_cast<float>(p.z));
    };
    for (const Imath::V3d& p : psurf.nodes) push_position(p);
    for (const EdgePoint& e : extra) push_position(extra_position(e));
    mesh.positions.push_back(0);
    mesh.node_color = psurf.node_colors;
    if (!mesh.node_color.empty())
        for (const EdgePoint& e : extra)
            mesh.node_color.push_back(Imath::V3f(e.mix([&](uint32_t n) { return Imath::V3d(psurf.node_colors[n]); })));
    return mesh;
}

}  // namespace peabody
