// A test hook, not a feature: stops the process at a named point of frame
// writing, so that a test can signal it exactly there rather than after a
// sleep that hopes to land mid-frame, or makes a frame fail there as a
// library error would (docs/rendering.md "Test hooks").
//
// With PEABODY_TEST_STOP_AT=POINT:FRAME in the environment (FRAME a whole
// number, compared as a number: "mid-write:03" is frame 3), the process
// raises SIGSTOP on itself when it reaches POINT of frame FRAME, once; the
// test waits for it to stop (waitpid with WUNTRACED), sends the signal it
// tests, then SIGCONT. The points:
//   before-frame   before the frame is posed and traced, once the frames
//                  before it are written
//   mid-write      an output's temporary file is open, no pixels written
//                  yet (its header may still be in the writer's buffer)
//   before-rename  an output's temporary file is whole and flushed, not yet
//                  renamed to its name
//   update-throws  does not stop: throws std::runtime_error where the
//                  frame's Embree scene is updated, as an Embree error there
//                  would (the frame fails, the others render)
// Without the variable (every real run) each call is one getenv.
#pragma once

#include <span>

namespace peabody {

void fault_point(const char* point, int frame);

// Whether fault_point(point, frame) would stop or throw: where a stop is to
// find something finished first (the frame loop finishes writing the frames
// before "before-frame" of the next, which it otherwise overlaps).
bool fault_point_armed(const char* point, int frame);

// Throws an input Error when PEABODY_TEST_STOP_AT is set but would never
// stop a render of `frames`: not POINT:FRAME, an unknown point, or a frame
// not rendered. A test with a typo in it must fail, not pass without
// stopping.
void check_fault_points(std::span<const int> frames);

}  // namespace peabody
