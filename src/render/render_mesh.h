// A psurf as triangles ready for Embree and for shading: built once per
// distinct psurf file and shared by every segment instancing it.
#pragma once

#include <Imath/ImathBox.h>
#include <Imath/ImathVec.h>

#include <cstdint>
#include <vector>

#include "core/psurf.h"

namespace peabody {

struct RenderMesh {
    // Vertex positions in float, 3 per vertex plus one float of padding at
    // the end, as Embree reads vertex buffers 16 bytes at a time. The
    // vertices are the psurf's nodes, in order, then the points where faces
    // that cross themselves are cut (render/triangulate.h), each on an edge
    // between two nodes.
    std::vector<float> positions;
    std::vector<uint32_t> indices;          // 3 vertex indices per triangle
    std::vector<uint32_t> triangle_face;    // the psurf face each triangle came from
    std::vector<uint32_t> triangle_attribute;
    // The face's unit normal by the right-hand rule (A.4.5), per triangle:
    // what flat shading uses and what decides the front side.
    std::vector<Imath::V3f> triangle_normal;
    // Shading normal at each triangle corner (3 per triangle): the face normal
    // for flat faces; for [smooth] faces, the node's normal averaged over the
    // smooth faces sharing it.
    std::vector<Imath::V3f> corner_normal;
    // Per vertex (a cut point mixes its edge's two nodes); empty unless the
    // psurf is node-coloured.
    std::vector<Imath::V3f> node_color;
    Imath::Box3d bounds;                 // of the rendered triangles' nodes

    size_t triangle_count() const { return triangle_face.size(); }
    bool node_colored() const { return !node_color.empty(); }
};

RenderMesh build_render_mesh(const Psurf& psurf);

}  // namespace peabody
