// The frames of one `peabody render` run, one after another: for each frame,
// skip it if --resume finds it written, pose the scene at the frame's time,
// move the Embree instances, trace, write every output, report progress.
// Errors of one frame do not stop the others; SIGINT and SIGTERM stop the
// run between tiles without writing the frame in flight (docs/rendering.md
// "Sequences").
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"
#include "motion/animation.h"
#include "progress.h"
#include "render/embree_scene.h"
#include "render/image_output.h"
#include "render/renderer.h"

namespace peabody::cli {

// How every frame is seen: a camera of the scene state (declared, or added by
// a camera motion), posed at the frame's time, or a fixed transform (from
// --camera-xform or the automatic view).
struct FrameCamera {
    enum Kind { SceneCamera, Fixed } kind = Fixed;
    size_t index = 0;  // SceneCamera: into the state's cameras
    Transform fixed;   // Fixed
    double fov = 0;
    std::string name;  // for messages and metadata

    RenderCamera at(const PosedScene& posed, int width, int height) const;
};

struct FrameJob {
    const Scene& scene;
    const Animation& animation;
    EmbreeScene& embree;  // built once; each frame re-poses it
    FrameCamera camera;
    int width = 0, height = 0;
    double fps = 24;
    bool default_lighting = false;  // the scene has no light: a headlight at the camera
    RenderSettings settings;        // frame and cancel are set per run
    ImageMetadata meta;             // frame, time and camera matrices are set per frame
    ImageOptions image_options;
    std::vector<std::string> outputs;  // -o patterns
    bool resume = false, quiet = false;
    ProgressMode progress = ProgressMode::None;
    int threads = 0;  // for the message only
};

// Renders `frames` in order; returns the command's exit status: 0, 1 if any
// frame failed or any output could not be written (each output's frames
// listed), 2 if a single frame's input was refused, 128 + the signal when
// interrupted.
int render_frames(FrameJob& job, const std::vector<int>& frames);

// "0, 1, 2, ... (61 in all)" for messages.
std::string frames_text(const std::vector<int>& frames);

}  // namespace peabody::cli
