// A scene read for rendering: the environment with its animation, and the
// camera transform (--camera-xform, a golden manifest's "camera_xform")
// evaluated as a peabody expression. Its diagnostics (those of the load,
// then the shot's warnings) are kept to be printed once, before the first
// frame or before the error that stops the command.
//
// It needs the language and the motions only, not the image libraries, so
// that `peabody render` can read its scene while the imaging module loads
// (imaging_module.h): on a quiet machine the module's some 260 shared
// libraries take about 0.4 s to load, as long as a scene of a million
// triangles takes to read.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cli_common.h"
#include "core/diagnostics.h"
#include "core/source.h"
#include "core/transform.h"
#include "motion/animation.h"

namespace peabody::cli {

class ShotScene {
public:
    // Loads `options.scene` (an environment, or a psurf file on its own),
    // then evaluates `camera_xform` when it is not
    // empty and the scene loaded without errors.
    ShotScene(const SceneOptions& options, const std::string& camera_xform);
    ShotScene(const ShotScene&) = delete;
    ShotScene& operator=(const ShotScene&) = delete;

    // A psurf file read as a scene on its own (`peabody render part.pss`):
    // the one segment of a figure at the origin, with no camera or light.
    bool psurf_on_its_own() const { return psurf_on_its_own_; }
    // Errors in the scene or the camera transform (in the diagnostics).
    bool has_errors() const { return sink_.has_errors(); }
    const Scene& scene() const { return scene_; }
    const SourceManager& sources() const { return sources_; }
    // Only without errors:
    const Animation& animation() const { return *animation_; }
    const std::optional<Transform>& camera_transform() const { return camera_transform_; }
    // The frames to render unless others are asked for (default_frames).
    // Throws an input Error when the motions span too many.
    std::vector<int> default_frames(double fps, size_t max_frames) const;

    // Where the shot built from this scene adds its warnings.
    DiagnosticSink& diagnostics() { return sink_; }
    // Prints the diagnostics, the first time only.
    void print_diagnostics();

private:
    SourceManager sources_;
    DiagnosticSink sink_;
    Scene scene_;
    std::optional<Animation> animation_;
    std::optional<Transform> camera_transform_;
    bool psurf_on_its_own_ = false;
    bool printed_ = false;
};

}  // namespace peabody::cli
