// What `peabody render` and `peabody golden` do alike before their first
// frame: read the shot's settings from their text (render's flags, or the
// "render" of a golden manifest, which records those flags), and build the
// shot (render/shot_renderer.h) for a scene read with its animation
// (shot_scene.h).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.h"
#include "shot_scene.h"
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

// The shot of `settings` for `scene` (which loaded without errors), seen
// through its camera transform when one was given; its warnings go to the
// scene's diagnostics. Throws what ShotRenderer's constructor throws.
std::unique_ptr<ShotRenderer> make_shot(ShotScene& scene, ShotSettings settings);

}  // namespace peabody::cli
