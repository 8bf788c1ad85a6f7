// A test hook, not a feature: stops the process at a named point of frame
// writing, so that a test can signal it exactly there rather than after a
// sleep that hopes to land mid-frame (docs/rendering.md "Test hooks").
//
// With PEABODY_TEST_STOP_AT=POINT:FRAME in the environment, the process
// raises SIGSTOP on itself when it reaches POINT of frame FRAME, once; the
// test waits for it to stop (waitpid with WUNTRACED), sends the signal it
// tests, then SIGCONT. The points:
//   before-frame   before the frame is posed and traced
//   mid-write      an output's temporary file is open and holds its header,
//                  no pixels yet
//   before-rename  an output's temporary file is whole and flushed, not yet
//                  renamed to its name
// Without the variable (every real run) each call is one getenv.
#pragma once

namespace peabody {

void fault_point(const char* point, int frame);

}  // namespace peabody
