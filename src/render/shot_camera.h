// Which camera a shot is seen through, and the automatic view of a shot
// without one (docs/rendering.md "Camera").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/pose.h"
#include "core/posing.h"
#include "core/transform.h"
#include "motion/animation.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/shot_settings.h"

namespace peabody {

// How every frame of a shot is seen: a camera of the scene, posed at each
// frame's time (camera motions move it), or a fixed transform (the
// settings' camera_transform, or the automatic view).
struct ShotCamera {
    enum Kind { SceneCamera, Fixed } kind = Fixed;
    size_t index = 0;  // SceneCamera: its camera id (Pose::cameras)
    Transform fixed;   // Fixed: camera to world
    double fov = 0;    // vertical field of view (rad)
    std::string name;  // the scene camera's, "command line" or "auto": for messages and metadata

    RenderCamera at(const Pose& pose, int width, int height) const;
};

// The camera `settings` ask for among `cameras` (a state's: the declared
// ones, then those camera motions add; the same list with the same fields of
// view at every time), with its field of view. Nothing when the settings
// give no transform and no name and there is no camera: the shot is then
// seen through its automatic view (automatic_view). Throws an input Error
// when settings.camera names no camera of `cameras`; `scene_path` names the
// scene in that message.
std::optional<ShotCamera> choose_camera(const ShotSettings& settings, const std::vector<PosedCamera>& cameras,
                                        const std::string& scene_path);

// A fixed ShotCamera "auto" at the settings' field of view (or 40 degrees),
// aimed at `bounds` by frame_bounds.
ShotCamera view_of_bounds(const Imath::Box3d& bounds, const ShotSettings& settings);

// The automatic view: view_of_bounds of the bounds of everything that
// renders in the still pose and at every frame of the motions' span at
// settings.fps (at most kFramingFrames of them, spread evenly). So it holds
// still through the shot, and is the same whichever frames a run renders.
// Moves `embree`'s instances through those poses (posed as a shot poses its
// frames: one SceneState and one Pose, filled again for each).
inline constexpr size_t kFramingFrames = 2000;
ShotCamera automatic_view(const Scene& scene, const Animation& animation, EmbreeScene& embree,
                          const ShotSettings& settings);

}  // namespace peabody
