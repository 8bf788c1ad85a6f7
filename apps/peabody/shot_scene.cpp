#include "shot_scene.h"

#include <utility>

#include "core/error.h"
#include "core/expression_text.h"
#include "core/loader.h"
#include "motion/frame_list.h"

namespace peabody::cli {

ShotScene::ShotScene(const SceneOptions& options, const std::string& camera_xform)
    : scene_(load_scene(options.scene, load_options(options), sources_, sink_)) {
    if (!camera_xform.empty() && !sink_.has_errors())
        camera_transform_ = evaluate_transform_text("--camera-xform", camera_xform, sources_, sink_);
    if (!sink_.has_errors()) animation_.emplace(scene_);
}

std::vector<int> ShotScene::default_frames(double fps, size_t max_frames) const {
    FrameList frames = peabody::default_frames(*animation_, fps, max_frames);
    if (!frames.ok()) throw input_error(frames.error);
    return std::move(frames.frames);
}

void ShotScene::print_diagnostics() {
    if (printed_) return;
    printed_ = true;
    cli::print_diagnostics(sink_, sources_);
}

}  // namespace peabody::cli
