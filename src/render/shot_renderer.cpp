#include "render/shot_renderer.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>

#include "core/error.h"
#include "core/version.h"
#include "motion/frame_list.h"
#include "render/fault_point.h"

namespace peabody {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_between(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

}  // namespace

std::vector<RenderLight> frame_lights(const EmbreeScene& embree, const RenderCamera& camera) {
    std::vector<RenderLight> lights;
    frame_lights(embree, camera, lights);
    return lights;
}

void frame_lights(const EmbreeScene& embree, const RenderCamera& camera, std::vector<RenderLight>& lights) {
    // Copy-assigned: the names are the same every frame, so their memory is kept.
    lights = embree.lights();
    if (lights.empty()) lights.push_back(default_light(camera));
}

ShotRenderer::ShotRenderer(const Scene& scene, const Animation& animation, const ShotSettings& settings,
                           DiagnosticSink& warnings)
    : scene_(scene), animation_(animation), settings_(settings), pose_(scene) {
    // The cameras and their fields of view are the same at every time; only
    // where they are moves.
    animation_.state_at(0, state_);
    const std::optional<ShotCamera> chosen = choose_camera(settings_, state_.cameras, scene_.path);
    // Psurfs and their bottom-level scenes are built once; each frame only
    // moves instances and re-commits the top level. Any pose does to build
    // from (every frame places every instance again): the description's own.
    pose_scene(scene_, initial_state(scene_), pose_);
    embree_.emplace(scene_, pose_);
    if (chosen)
        camera_ = *chosen;
    else
        camera_ = automatic_view(scene_, animation_, *embree_, settings_);
    default_lighting_ = embree_->lights().empty();
    // At the top of the scene's own file (the loader's first inclusion), as
    // a compiler puts a warning about a whole file.
    if (default_lighting_)
        warnings.warning(SourceLoc{0, 0},
                         "the scene has no light; rendering with a default headlight at the camera, "
                         "colour (0.8, 0.8, 0.8), ambient (0.5, 0.5, 0.5) (docs/rendering.md)");

    ImageMetadata& m = metadata_;
    m.software = fmt::format("peabody {}", kVersion);
    // Absolute, so that a farm task and a local render of the same file,
    // started from different folders, record the same scene.
    std::error_code ec;
    m.scene = std::filesystem::weakly_canonical(std::filesystem::absolute(scene_.path), ec).string();
    if (ec) m.scene = scene_.path;
    m.camera = camera_.name;
    m.spp = settings_.spp;
    m.fps = settings_.fps;
    // Every segment of every figure in order, geometry or not: the numbering
    // of RenderInstance::segment_id (the segment_id layer), which counts the
    // segments without geometry too, so that each id has its name.
    for (const Figure& f : scene_.figures)
        for (const Segment& seg : f.segments) m.segment_names.push_back(f.name + "." + seg.name);
    for (const Figure& f : scene_.figures) m.figure_names.push_back(f.name);
    // The same lights, in the same order, every frame; only their colours change.
    for (const RenderLight& l : frame_lights(*embree_, RenderCamera{})) m.lights.push_back(LightRecord{l.name, {}, {}});
}

FrameTimes ShotRenderer::pose(int frame) {
    FrameTimes t;
    const auto start = Clock::now();
    // Into the state and pose of the frame before: the same buffers.
    animation_.state_at(frame_time(frame, settings_.fps), state_);
    const auto posing = Clock::now();
    pose_scene(scene_, state_, pose_);
    const auto updating = Clock::now();
    fault_point("update-throws", frame);
    embree_->update(pose_);
    const auto end = Clock::now();
    t.state_at = seconds_between(start, posing);
    t.pose_scene = seconds_between(posing, updating);
    t.update = seconds_between(updating, end);
    t.top_commit = embree_->stats().top_commit_ms / 1e3;
    return t;
}

ShotFrame ShotRenderer::render(int frame, const std::atomic<bool>* cancel) {
    ShotFrame out;
    render(frame, out, cancel);
    return out;
}

void ShotRenderer::render(int frame, ShotFrame& out, const std::atomic<bool>* cancel) {
    FrameTimes times = pose(frame);
    const auto start = Clock::now();
    const RenderCamera camera = camera_.at(pose_, settings_.width, settings_.height);
    frame_lights(*embree_, camera, lights_);
    check_render_extent(*embree_, lights_, camera);

    RenderSettings trace;
    trace.spp = settings_.spp;
    trace.frame = static_cast<uint32_t>(frame);  // keys the sample pattern
    trace.falloff = settings_.falloff;
    trace.aovs = settings_.aovs;
    trace.cancel = cancel;
    RenderStats stats;
    render_image(*embree_, lights_, camera, trace, out.film, workspace_, &stats);

    // Copy-assigned into the frame's metadata: its strings keep their memory.
    out.metadata = metadata_;
    ImageMetadata& m = out.metadata;
    m.frame = frame;
    m.time = frame_time(frame, settings_.fps);
    m.world_to_camera = camera.world_to_camera_exr();
    m.world_to_ndc = camera.world_to_ndc();
    m.render_seconds = stats.seconds;
    // The colours as evaluated at this frame, which relighting scales from.
    for (size_t l = 0; l < lights_.size(); ++l) {
        m.lights[l].color = lights_[l].color;
        m.lights[l].ambient = lights_[l].ambient;
    }
    times.render = seconds_between(start, Clock::now());
    out.stats = stats;
    out.times = times;
}

}  // namespace peabody
