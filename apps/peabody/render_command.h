// `peabody render SCENE -o PATTERN ...`: load, build the Embree scene once,
// then for each frame pose the scene at its time, re-commit, trace and write
// every output (docs/rendering.md).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "cli_common.h"

namespace peabody::cli {

struct RenderOptions {
    SceneOptions scene;
    std::vector<std::string> outputs;
    std::string resolution = "960x540";
    int spp = 16;
    int threads = 0;
    int frame = 1;
    std::string frames;        // --frames list; empty: --frame, else the motions' span
    double fps = 24;
    std::string progress = "auto";
    bool resume = false;
    std::string camera, camera_xform;
    double fov_deg = 0;  // 0: the camera's own, or 40
    std::string falloff = "none";
    bool float_exr = false;
    std::string compression = "zip";
    std::string aovs = "all";
    std::string display, view;
    bool quiet = false;
    bool stamp = false;  // record the date and render time in the images
    bool camera_given = false, camera_xform_given = false;  // even when empty
    bool frame_given = false, frames_given = false;
};

// The words of --aov, as --help shows them and completion offers them; the
// render command (imaging/render_command.cpp) says which layers each selects.
inline const std::vector<std::string> kAovNames{"all",     "none", "Z",     "N",     "albedo",
                                                "ids",     "ambient", "unlit", "lights"};
// Other spellings --aov takes without showing them: the ids' channel names,
// and a light for the lights.
inline const std::vector<std::string> kAovOtherSpellings{"segment_id", "figure_id", "light"};

CLI::App* add_render_command(CLI::App& app, RenderOptions& opts);

// For a parse error of `render`: " (did you mean -o out.png?)" when an
// argument left over looks like an image's name (`render scene.env
// out.png`), else empty.
std::string output_hint(const CLI::App& render);
class ShotScene;
// Renders `scene`, which the executable read from opts.scene (and
// opts.camera_xform) while it loaded the imaging module (shot_scene.h).
int run_render(const RenderOptions& opts, ShotScene& scene);

}  // namespace peabody::cli
