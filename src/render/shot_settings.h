// How a shot is rendered: everything that decides its pixels besides the
// scene and the frame number. `peabody render` fills it from its options,
// `peabody golden` from a manifest, the benchmarks from their constants.
// How the files are written (half or float EXR, compression, the display
// transform) is the image writer's business (image_output.h), not the shot's.
#pragma once

#include <optional>
#include <string>

#include "core/transform.h"
#include "render/film.h"
#include "render/shading.h"

namespace peabody {

struct ShotSettings {
    int width = 960, height = 540;
    int spp = 16;
    double fps = 24;  // frame f is posed at time f / fps
    // The camera, in order of precedence (docs/rendering.md "Camera"): a
    // fixed transform (render --camera-xform); the camera of the scene named
    // `camera` (render --camera); the scene's first camera; else the
    // automatic view of the whole shot.
    std::optional<Transform> camera_transform;
    std::string camera;
    double fov = 0;  // vertical field of view (rad); 0: the scene camera's own, else 40 degrees
    Falloff falloff = Falloff::None;
    AovSelection aovs;
};

}  // namespace peabody
