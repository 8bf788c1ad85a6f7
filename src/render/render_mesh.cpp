#include "render/render_mesh.h"

#include "render/triangulate.h"

namespace peabody {

RenderMesh build_render_mesh(const Psurf& psurf) {
    RenderMesh mesh;
    const size_t faces = psurf.face_count();
    std::vector<Imath::V3d> polygon;
    std::vector<Triangle> triangles;

    // Unit normal of every renderable face; zero for faces that are not.
    std::vector<Imath::V3d> face_normal(faces, Imath::V3d(0, 0, 0));
    std::vector<Imath::V3d> node_normal(psurf.nodes.size(), Imath::V3d(0, 0, 0));
    for (size_t f = 0; f < faces; ++f) {
        if (psurf.face_degenerate(f)) continue;
        polygon.clear();
        for (uint32_t k = psurf.face_start[f]; k < psurf.face_start[f + 1]; ++k)
            polygon.push_back(psurf.nodes[psurf.face_vertices[k]]);
        const Imath::V3d n = newell_normal(polygon);
        if (n.length() == 0) continue;
        face_normal[f] = n.normalized();
        // Each smooth face counts once per node, whatever its size: the
        // average of unit normals, as Jack's Gouraud shading does, rather than
        // an area weighting that lets one big face dominate.
        if (psurf.face_smooth[f])
            for (uint32_t k = psurf.face_start[f]; k < psurf.face_start[f + 1]; ++k)
                node_normal[psurf.face_vertices[k]] += face_normal[f];
    }
    for (Imath::V3d& n : node_normal)
        if (n.length() > 0) n.normalize();

    // Faces that cross themselves are cut at points on their edges
    // (render/triangulate.h): vertices after the nodes, each mixed from the
    // two nodes of its edge.
    struct ExtraVertex {
        uint32_t from, to;  // nodes
        double s;
    };
    std::vector<ExtraVertex> extra;
    std::vector<EdgePoint> edge_points;
    const uint32_t node_count = static_cast<uint32_t>(psurf.nodes.size());
    auto extra_position = [&](const ExtraVertex& e) {
        return psurf.nodes[e.from] + (psurf.nodes[e.to] - psurf.nodes[e.from]) * e.s;
    };
    for (size_t f = 0; f < faces; ++f) {
        if (face_normal[f].length() == 0) continue;
        const uint32_t first = psurf.face_start[f];
        const uint32_t size = psurf.face_start[f + 1] - first;
        polygon.clear();
        for (uint32_t k = first; k < psurf.face_start[f + 1]; ++k) polygon.push_back(psurf.nodes[psurf.face_vertices[k]]);
        triangles.clear();
        edge_points.clear();
        triangulate_polygon(polygon, triangles, edge_points);
        const uint32_t first_extra = node_count + static_cast<uint32_t>(extra.size());
        for (const EdgePoint& e : edge_points)
            extra.push_back({psurf.face_vertices[first + e.from], psurf.face_vertices[first + e.to], e.s});
        const bool smooth = psurf.face_smooth[f];
        const Imath::V3f fn(face_normal[f]);
        auto shading_normal = [&](uint32_t node) {
            if (!smooth) return fn;
            Imath::V3d nn = node < node_count ? node_normal[node] : [&] {
                const ExtraVertex& e = extra[node - node_count];
                return node_normal[e.from] * (1 - e.s) + node_normal[e.to] * e.s;
            }();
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
    mesh.positions.reserve((psurf.nodes.size() + extra.size()) * 3 + 1);
    auto push_position = [&](const Imath::V3d& p) {
        mesh.positions.push_back(static_cast<float>(p.x));
        mesh.positions.push_back(static_cast<float>(p.y));
        mesh.positions.push_back(static_cast<float>(p.z));
    };
    for (const Imath::V3d& p : psurf.nodes) push_position(p);
    for (const ExtraVertex& e : extra) push_position(extra_position(e));
    mesh.positions.push_back(0);
    mesh.node_color = psurf.node_colors;
    if (!mesh.node_color.empty())
        for (const ExtraVertex& e : extra)
            mesh.node_color.push_back(mesh.node_color[e.from] * static_cast<float>(1 - e.s) +
                                      mesh.node_color[e.to] * static_cast<float>(e.s));
    return mesh;
}

}  // namespace peabody
