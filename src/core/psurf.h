// A psurf: the polygon geometry of a segment (reference A.4).
//
// Stored flat (structure of arrays) because psurfs reach millions of faces and
// the renderer hands these arrays straight to Embree.
#pragma once

#include <Imath/ImathVec.h>

#include <cstdint>
#include <string>
#include <vector>

namespace peabody {

struct Psurf {
    static constexpr uint32_t kMaxFaceVertices = 256;  // A.4: the predefined limit

    bool big = false;  // the [big] flag (A.4.4); kept, no effect on rendering

    std::vector<Imath::V3d> nodes;  // node coordinates in the segment frame (cm)
    // One colour per node when the psurf is node-coloured (A.4.3), else empty.
    std::vector<Imath::V3f> node_colors;

    // Face f has vertices face_vertices[face_start[f] .. face_start[f+1]), as
    // 0-based node indices (the file's indices are 1-based).
    std::vector<uint32_t> face_start{0};
    std::vector<uint32_t> face_vertices;
    std::vector<uint32_t> face_attribute;  // attribute index (A.4.1), carried over
    std::vector<uint8_t> face_smooth;      // 1 when [smooth] (A.4.2)

    // First face of each concatenated component (A.4: several psurfs in a file).
    std::vector<uint32_t> component_first_face;

    size_t face_count() const { return face_attribute.size(); }
    uint32_t face_size(size_t f) const { return face_start[f + 1] - face_start[f]; }
    bool node_colored() const { return !node_colors.empty(); }
    // Faces of one or two vertices are points and wire edges: loaded, never rendered.
    bool face_degenerate(size_t f) const { return face_size(f) < 3; }
    // Highest attribute index used + 1 (0 for a psurf without faces).
    uint32_t attribute_count() const;

    bool operator==(const Psurf&) const = default;
};

}  // namespace peabody
