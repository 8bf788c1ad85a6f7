// The baseline of `scripts/bench shot`: the least a renderer of a peabody
// shot has to do, written straight against Embree, to measure peabody's
// `render` against.
//
//   load      the environment and its psurfs with peabody's own loader
//             (load_scene: the same parse of the same .pss files), each
//             distinct psurf fanned into triangles, one Embree geometry and
//             bottom-level scene each (Embree's default build quality), one
//             instance per segment in a top-level scene
//   per frame the pose at f / fps with peabody's Animation and pose_scene
//             into one reused Pose (so the poses are peabody's), each
//             instance's transform set and the top level re-committed;
//             then over 16x16 tiles with
//             tbb::parallel_for: per pixel `spp` jittered samples
//             (stratified, a hash of frame, pixel and sample), one
//             rtcIntersect1 each, and on a front face one rtcOccluded1 per
//             light on that side; Phong shading (ambient, diffuse, specular
//             from the face's attribute, smooth faces interpolating node
//             normals); a box filter; an 8-bit sRGB PPM written per frame
//
// It is a whole run of its own, as `peabody render` is: an executable of its
// own (bench/minimal_embree_main.cpp, `minimal_embree SCENE OUT_DIR`), which
// the bench runs as a child process and times from spawn to exit. Node-coloured psurfs, inverse-square falloff and
// lights with geometry are not handled: the bench's scene has none.
#pragma once

#include <string>

namespace peabody::bench {

struct MinimalOptions {
    std::string scene;    // the environment
    std::string out_dir;  // frame.####.ppm go here (it must exist)
    int first_frame = 0, last_frame = 0;
    double fps = 24;
    int width = 640, height = 480, spp = 4;
};

// Renders the frames; after the last one prints on stdout one line
//   minimal: triangles=T instances=I load_s=L frames_s=F write_s=W primary_rays=P shadow_rays=S
// and one line per frame
//   coverage FRAME C
// (C = the share of primary rays that hit). Returns the exit status: 0, or 1
// after an error (printed on stderr).
int run_minimal_embree(const MinimalOptions& options);

}  // namespace peabody::bench
