// The minimal Embree renderer (bench/minimal_embree.h) as an executable of
// its own, which `scripts/bench shot` runs and times against `peabody
// render`:
//
//   minimal_embree SCENE OUT_DIR
//
// renders the bench's shot (bench/shot_scene.h: its frames, frame rate,
// resolution and samples) of SCENE into OUT_DIR/frame.####.ppm. It is its
// own executable so that it links only what such a renderer needs (the
// language and motion libraries, Embree, TBB): not OpenImageIO, with which
// shot_bench reads the frames back, and whose 260 shared libraries took
// about 1.1 s to load at every start on the development machine.
#include <cstdio>

#include "minimal_embree.h"
#include "shot_scene.h"

int main(int argc, char** argv) {
    using namespace peabody::bench;
    if (argc != 3) {
        std::fprintf(stderr, "usage: minimal_embree SCENE OUT_DIR\n");
        return 2;
    }
    MinimalOptions o;
    o.scene = argv[1];
    o.out_dir = argv[2];
    o.first_frame = kShotFirstFrame;
    o.last_frame = kShotLastFrame;
    o.fps = kShotFps;
    o.width = kShotWidth;
    o.height = kShotHeight;
    o.spp = kShotSpp;
    return run_minimal_embree(o);
}
