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

    for (size_t f = 0; f < faces; ++f) {
        if (face_normal[f].length() == 0) continue;
        const uint32_t first = psurf.face_start[f];
        polygon.clear();
        for (uint32_t k = first; k < psurf.face_start[f + 1]; ++k) polygon.push_back(psurf.nodes[psurf.face_vertices[k]]);
        triangles.clear();
        triangulate_polygon(polygon, triangles);
        const Imath::V3f fn(face_normal[f]);
        for (const Triangle& t : triangles) {
            for (uint32_t corner : t) {
                const uint32_t node = psurf.face_vertices[first + corner];
                mesh.indices.push_back(node);
                const Imath::V3d& nn = node_normal[node];
                mesh.corner_normal.push_back(psurf.face_smooth[f] && nn.length() > 0 ? Imath::V3f(nn) : fn);
                mesh.bounds.extendBy(psurf.nodes[node]);
            }
            mesh.triangle_face.push_back(static_cast<uint32_t>(f));
            mesh.triangle_attribute.push_back(psurf.face_attribute[f]);
            mesh.triangle_normal.push_back(fn);
        }
    }
    mesh.positions.reserve(psurf.nodes.size() * 3 + 1);
    for (const Imath::V3d& p : psurf.nodes) {
        mesh.positions.push_back(static_cast<float>(p.x));
        mesh.positions.push_back(static_cast<float>(p.y));
        mesh.positions.push_back(static_cast<float>(p.z));
    }
    mesh.positions.push_back(0);
    mesh.node_color = psurf.node_colors;
    return mesh;
}

}  // namespace peabody
