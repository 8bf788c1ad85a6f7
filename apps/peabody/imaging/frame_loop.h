// The frames of one `peabody render` run, one after another: for each frame,
// skip it if --resume finds it written, render it through the shot (pose at
// the frame's time, move the Embree instances, trace), write every output,
// report progress. An error of one frame (in posing, Embree or tracing: an
// Error or any other exception) or of one output does not stop the others:
// each is reported, naming its frame, and the run goes on. SIGINT and
// SIGTERM stop the run between tiles without writing the frame in flight
// (docs/rendering.md "Sequences").
#pragma once

#include <string>
#include <vector>

#include "progress.h"
#include "render/image_output.h"
#include "render/shot_renderer.h"

namespace peabody::cli {

struct FrameJob {
    ShotRenderer& shot;
    const char* command = "peabody render";  // what messages begin with
    // By output: the peabody:fingerprint its files record and --resume
    // compares (render_fingerprints), one for each of `outputs`.
    std::vector<std::string> fingerprints;
    bool stamp = false;  // --stamp: the date and the render time in each image
    ImageOptions image_options;
    std::vector<std::string> outputs;  // -o patterns
    bool resume = false, quiet = false;
    ProgressMode progress = ProgressMode::None;
    int threads = 0;  // for the message only
};

// Renders `frames` in order; returns the command's exit status: 0, 1 if any
// frame failed or any output could not be written (each output's frames
// listed), 2 if a single frame's input was refused (it lies beyond the
// coordinates that can be traced), 128 + the signal when interrupted.
int render_frames(const FrameJob& job, const std::vector<int>& frames);

// "0, 1, 2, ... (61 in all)" for messages.
std::string frames_text(const std::vector<int>& frames);

}  // namespace peabody::cli
