// The scene `scripts/bench shot` renders, generated into a folder as a user
// would have it on disk: one environment (shot.env) and one text psurf per
// segment.
//
// A creature of 20 segments in one figure (a pelvis, a spine of two, a chest,
// neck and head, two arms and two legs of three segments each, a tail of two),
// joined by 19 joints of one to three rotations; every joint and the figure
// itself move over the whole shot, so that no two frames have the same pose.
// Two lights, each the light segment of a figure of its own, and a declared
// camera, so that the framing never depends on the pose. The segments'
// psurfs share the triangle budget evenly: smooth ellipsoids (quads, with a
// triangle fan at each pole, two attributes) and flat boxes (quads).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

namespace peabody::bench {

inline constexpr int kShotSegments = 20;
inline constexpr int kShotFirstFrame = 0, kShotLastFrame = 47;  // 48 frames at 24 fps: 0 to 1.958 s
inline constexpr double kShotFps = 24;
// What both renderers render it at: 640x480, 4 samples per pixel.
inline constexpr int kShotWidth = 640, kShotHeight = 480, kShotSpp = 4;

struct ShotScene {
    std::filesystem::path env;  // the environment to render
    size_t triangles = 0;       // in all psurfs, as the renderers triangulate them (a face of n corners: n - 2)
    size_t psurf_bytes = 0;     // of all the psurf files
    int segments = 0, joints = 0, lights = 0, motions = 0;
};

// Writes the scene into `folder` (which must exist) with at least
// `min_triangles` triangles in all; throws std::runtime_error when a file
// cannot be written.
ShotScene write_shot_scene(const std::filesystem::path& folder, size_t min_triangles);

}  // namespace peabody::bench
