// Limits on what one input may make peabody do. They are not language limits
// (those, like the 256 vertices of a face or the 8 levels of file nesting,
// are in the reference and fixed): they turn a hostile or broken file into a
// positioned error instead of an exhausted stack or memory. Every one can be
// raised with `--limit NAME=VALUE` (docs/limits.md, apps/peabody/limits.cpp).
#pragma once

#include <cstdint>

namespace peabody {

struct InputLimits {
    // The height of one expression's tree: each operator, parenthesis, unary
    // minus, call and vector adds a level. Parsing, evaluating and freeing
    // an expression recurse this deep.
    int expression_depth = 256;
    // Blocks inside blocks (figure { segment { site ... } }).
    int block_depth = 64;
    // Bytes of any one file read: an environment, include, figure, posture,
    // motion group or psurf file. Stops a device or a runaway generator from
    // filling memory.
    uint64_t file_bytes = uint64_t{1} << 31;  // 2 GiB
    // Per psurf file: nodes, faces, and face vertices summed over its faces.
    uint64_t psurf_nodes = 16'000'000;
    uint64_t psurf_faces = 16'000'000;
    uint64_t psurf_face_vertices = 64'000'000;
    // Path samples (A.3.3) summed over every path declared: each is posed and
    // shown by inspect, so a few lines of text must not ask for gigabytes.
    uint64_t path_samples = 100'000;
    // Values held by vectors, summed over every vector an environment builds,
    // a copy of a vector variable counted again each time it is used.
    uint64_t vector_values = 1'000'000;
    // Files read in one load, every include and figure, posture or motion
    // group file counted each time: files that include the next one six times
    // each, eight deep, would otherwise be read 6^8 times.
    uint64_t files_read = 10'000;
};

// Not a limit but a bound of precision: a distance beyond it (10^10 km) leaves
// no bits for a centimetre, and Embree's float geometry cannot hold it. Written
// distances are held to it where they are read; the renderer checks the
// posed extent against it too.
inline constexpr double kMaxDistanceCm = 1e15;

// The largest value an override may set a depth to: deeper recursion than
// this could overflow the default 8 MiB stack whatever the limit says.
inline constexpr int kMaxSafeExpressionDepth = 4000;
inline constexpr int kMaxSafeBlockDepth = 1000;

}  // namespace peabody
