// A shot: a scene, its animation and the settings it is rendered with,
// rendered frame by frame. The one way peabody renders frames: `peabody
// render`, `peabody golden`, the benchmarks and the tests all go through it.
//
//     ShotRenderer shot(scene, animation, settings, sink);  // Embree scene built once, camera chosen
//     ShotFrame f = shot.render(7);                          // pose(t = 7 / fps), trace, metadata
//     write_image("out.0007.exr", f.film, f.metadata, ...);
//
// It owns what a frame looks like: the camera (docs/rendering.md "Camera":
// a fixed transform, a scene camera by name, the first scene camera, or the
// automatic view of the whole shot), the default headlight of a scene
// without lights, and the metadata of each frame. Writing files, --resume,
// progress and signals are the command's.
//
// A frame's pixels depend only on the scene, the settings and the frame
// number: never on the frames rendered before it, nor on the thread count.
#pragma once

#include <atomic>
#include <optional>
#include <vector>

#include "core/diagnostics.h"
#include "core/pose.h"
#include "core/posing.h"
#include "core/scene.h"
#include "motion/animation.h"
#include "render/embree_scene.h"
#include "render/film.h"
#include "render/image_output.h"
#include "render/renderer.h"
#include "render/shot_camera.h"
#include "render/shot_settings.h"

namespace peabody {

// Where a frame's time went, in seconds: posing it (evaluating the motions
// at its time, forward kinematics, moving the Embree instances and
// re-committing the top level), then rendering it (camera, lights, tracing
// and shading, metadata).
struct FrameTimes {
    double state_at = 0, pose_scene = 0, update = 0;
    double top_commit = 0;  // the part of update spent re-committing top levels
    double render = 0;
    double pose() const { return state_at + pose_scene + update; }
};

// The lights a frame is rendered with: the scene's as posed in `embree`, or,
// in a scene without lights, the default headlight at the camera
// (default_light).
std::vector<RenderLight> frame_lights(const EmbreeScene& embree, const RenderCamera& camera);
// The same into `lights`, whose memory (names included) is reused.
void frame_lights(const EmbreeScene& embree, const RenderCamera& camera, std::vector<RenderLight>& lights);

struct ShotFrame {
    Film film;  // incomplete when the render was cancelled: never to be written
    // What write_image records, but for what only the command knows:
    // fingerprint (--resume), stamped and date_time (--stamp).
    ImageMetadata metadata;
    RenderStats stats;
    FrameTimes times;
};

class ShotRenderer {
public:
    // Chooses the camera, builds the Embree scene and, without a camera,
    // frames the whole shot. Warns in `warnings` when the scene has no light
    // (it then renders with the default headlight). Throws Error: of kind
    // Input when settings.camera names no camera of the scene, else when
    // Embree fails. `scene` and `animation` must outlive the shot.
    ShotRenderer(const Scene& scene, const Animation& animation, const ShotSettings& settings,
                 DiagnosticSink& warnings);
    ShotRenderer(const ShotRenderer&) = delete;
    ShotRenderer& operator=(const ShotRenderer&) = delete;

    // Renders frame `frame`: poses the scene at its time, f / fps, directly
    // (never by stepping from an earlier frame), traces it as the camera
    // sees it and returns the film with its metadata. `cancel`, when it
    // becomes true, stops the trace between tiles (the film is then
    // incomplete). Throws Error: of kind Input when something to render lies
    // beyond the coordinates that can be traced, else when posing or Embree
    // fails. After an error the next frame renders as if it had not happened.
    ShotFrame render(int frame, const std::atomic<bool>* cancel = nullptr);
    // The same into `out`, whose film's memory is reused when the layers
    // stay the same, and its metadata's: a sequence's frames allocate their
    // film once. `out` holds only this frame's results afterwards, whatever
    // it held before.
    void render(int frame, ShotFrame& out, const std::atomic<bool>* cancel = nullptr);

    // The first half of render(): poses the scene at the frame's time and
    // moves the Embree instances there. Alone, it measures posing.
    FrameTimes pose(int frame);

    const ShotSettings& settings() const { return settings_; }
    const ShotCamera& camera() const { return camera_; }
    // The scene has no light: every frame is lit by the default headlight.
    bool default_lighting() const { return default_lighting_; }
    const EmbreeScene& embree() const { return *embree_; }  // for statistics

private:
    const Scene& scene_;
    const Animation& animation_;
    ShotSettings settings_;
    std::optional<EmbreeScene> embree_;  // built in the constructor's body, where its errors are caught
    ShotCamera camera_;
    bool default_lighting_ = false;
    // The state and pose of the latest frame, filled again for each: after
    // the first frame, posing allocates nothing.
    SceneState state_;
    Pose pose_;
    std::vector<RenderLight> lights_;  // the latest frame's (frame_lights)
    RenderWorkspace workspace_;        // the render's working memory, kept from frame to frame
    // What every frame's metadata shares, and the lights' layer names in
    // the order of lights_ (their colours are each frame's).
    ImageMetadata metadata_;
};

}  // namespace peabody
