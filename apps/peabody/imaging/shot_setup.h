// What `peabody render` and `peabody golden` do alike before their first
// frame: read the shot's settings from their text (render's flags, or the
// "render" of a golden manifest, which records those flags), load the scene
// with its animation, and build the shot (render/shot_renderer.h).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.h"
#include "core/diagnostics.h"
#include "core/source.h"
#include "motion/animation.h"
#include "motion/frame_list.h"
#include "render/shot_renderer.h"
#include "render/shot_settings.h"

namespace peabody::cli {

// The settings given as text, checked: the resolution WIDTHxHEIGHT within
// the limits resolution and pixels, spp within the limit spp, the falloff by
// name ("none", "inverse-square"), the field of view in degrees (0: the
// camera's own). A camera or camera transform given (even empty) must not be
// empty; the transform is evaluated with the scene (ShotScene). Throws an
// input Error naming the render flag at fault.
ShotSettings read_shot_settings(const std::string& resolution, int spp, double fps, double fov_deg,
                                const std::string& falloff, const std::optional<std::string>& camera,
                                const std::optional<std::string>& camera_xform, const Limits& limits);

// The falloff's name, as --falloff and a manifest write it.
std::string falloff_name(Falloff falloff);

// A scene read for rendering: the environment with its animation, and the
// camera transform (--camera-xform, a manifest's "camera_xform") evaluated
// as a peabody expression. Its diagnostics (those of the load, then the
// shot's warnings) are kept to be printed once, before the first frame or
// before the error that stops the command.
class ShotScene {
public:
    // Loads `options.scene`, then evaluates `camera_xform` when it is not
    // empty and the scene loaded without errors.
    ShotScene(const SceneOptions& options, const std::string& camera_xform);
    ShotScene(const ShotScene&) = delete;
    ShotScene& operator=(const ShotScene&) = delete;

    // Errors in the scene or the camera transform (in the diagnostics).
    bool has_errors() const { return sink_.has_errors(); }
    const Scene& scene() const { return scene_; }
    const SourceManager& sources() const { return sources_; }
    // The frames to render unless others are asked for (default_frames).
    // Throws an input Error when the motions span too many. Only without
    // errors, as what follows.
    std::vector<int> default_frames(double fps, size_t max_frames) const;
    // The shot of `settings`, seen through the camera transform when one
    // was given. Throws what ShotRenderer's constructor throws.
    std::unique_ptr<ShotRenderer> shot(ShotSettings settings);

    // Prints the diagnostics, the first time only.
    void print_diagnostics();

private:
    SourceManager sources_;
    DiagnosticSink sink_;
    Scene scene_;
    std::optional<Animation> animation_;
    std::optional<Transform> camera_transform_;
    bool printed_ = false;
};

}  // namespace peabody::cli
