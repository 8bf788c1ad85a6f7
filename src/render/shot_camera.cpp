#include "render/shot_camera.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "core/suggest.h"
#include "core/units.h"
#include "motion/frame_list.h"

namespace peabody {

namespace {

constexpr double kDefaultFov = 40 * kDegree;

std::string cameras_list(const std::vector<PosedCamera>& cameras) {
    std::string s;
    for (const PosedCamera& c : cameras) s += (s.empty() ? "" : ", ") + c.name;
    return s.empty() ? "the scene has no camera" : "cameras: " + s;
}

}  // namespace

RenderCamera ShotCamera::at(const Pose& pose, int width, int height) const {
    RenderCamera camera;
    camera.camera_to_world = kind == SceneCamera ? pose.cameras[index].global : fixed;
    camera.width = width;
    camera.height = height;
    camera.fov = fov;
    return camera;
}

std::optional<ShotCamera> choose_camera(const ShotSettings& settings, const std::vector<PosedCamera>& cameras,
                                        const std::string& scene_path) {
    ShotCamera choice;
    if (settings.camera_transform) {
        choice.kind = ShotCamera::Fixed;
        choice.fixed = *settings.camera_transform;
        choice.name = "command line";
        choice.fov = settings.fov > 0 ? settings.fov : kDefaultFov;
        return choice;
    }
    if (settings.camera.empty() && cameras.empty()) return std::nullopt;
    const std::string wanted = settings.camera.empty() ? cameras.front().name : settings.camera;
    auto it = std::find_if(cameras.begin(), cameras.end(), [&](const PosedCamera& c) { return c.name == wanted; });
    if (it == cameras.end())
        throw input_error(fmt::format("--camera: no camera '{}' in {} ({}){}", settings.camera, scene_path,
                                      cameras_list(cameras), did_you_mean_name(settings.camera, cameras)));
    choice.kind = ShotCamera::SceneCamera;
    choice.index = static_cast<size_t>(it - cameras.begin());
    choice.name = it->name;
    choice.fov = settings.fov > 0 ? settings.fov : it->fov;
    return choice;
}

ShotCamera view_of_bounds(const Imath::Box3d& bounds, const ShotSettings& settings) {
    ShotCamera view;
    view.kind = ShotCamera::Fixed;
    view.fov = settings.fov > 0 ? settings.fov : kDefaultFov;
    view.fixed = frame_bounds(bounds, settings.width, settings.height, view.fov).camera_to_world;
    view.name = "auto";
    return view;
}

ShotCamera automatic_view(const Scene& scene, const Animation& animation, EmbreeScene& embree,
                          const ShotSettings& settings) {
    // Independent of which frames a run renders, so that a shot split
    // across processes is seen the same way: the still pose and every frame
    // of the motions' span at this fps.
    SceneState state = initial_state(scene);
    Pose pose(scene);
    pose_scene(scene, state, pose);
    embree.update(pose);
    Imath::Box3d bounds = embree.world_bounds();
    if (animation.span()) {
        // At most kFramingFrames evenly spread frames: a very long shot is
        // not posed frame by frame just to aim the camera.
        const FrameList span = frames_spanning(animation.span()->first, animation.span()->second, settings.fps);
        const size_t n = span.frames.size(), samples = std::min(n, kFramingFrames);
        for (size_t i = 0; i < samples; ++i) {
            const int f = span.frames[samples == 1 ? 0 : i * (n - 1) / (samples - 1)];
            animation.state_at(frame_time(f, settings.fps), state);
            pose_scene(scene, state, pose);
            embree.update(pose);
            bounds.extendBy(embree.world_bounds());
        }
    }
    return view_of_bounds(bounds, settings);
}

}  // namespace peabody
