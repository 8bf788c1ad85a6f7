#include "render_command.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/error.h"
#include "frame_files.h"
#include "frame_loop.h"
#include "progress.h"
#include "render/image_output.h"
#include "render/output_names.h"
#include "render_fingerprint.h"
#include "shot_setup.h"

namespace peabody::cli {

namespace {

constexpr const char* kCommand = "peabody render";

AovSelection parse_aovs(const std::string& text) {
    AovSelection sel = AovSelection::none();
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        if (item == "all") sel = AovSelection{};
        else if (item == "none") sel = AovSelection::none();
        else if (item == "Z") sel.z = true;
        else if (item == "N") sel.normal = true;
        else if (item == "albedo") sel.albedo = true;
        else if (item == "ids" || item == "segment_id" || item == "figure_id") sel.ids = true;
        else if (item == "ambient") sel.ambient = true;
        else if (item == "unlit") sel.unlit = true;
        else if (item == "lights" || item == "light") sel.lights = true;
        else  // refused as the option was parsed (list_of); kept for callers that skip it
            throw input_error(fmt::format("--aov: unknown layer '{}'", item));
    }
    return sel;
}

// Every output name is checked before a long render, not after it.
void check_outputs(const RenderOptions& o, const std::vector<int>& frames, const ImageOptions& image_options) {
    for (const std::string& pattern : o.outputs) {
        if (frames.size() > 1 && !has_frame_field(pattern))
            throw input_error(fmt::format(
                "-o {} names one file for {} frames ({}); put #### or %04d in it for the frame number, or render "
                "one frame with --frame",
                pattern, frames.size(), frames_text(frames)));
        check_image_output(expand_frame_pattern(pattern, frames.front()), image_options);
    }
}

int render(const RenderOptions& o, ShotScene& loaded, bool& reached_scene) {
    const Limits limits = limits_of(o.scene);
    ShotSettings settings = read_shot_settings(
        o.resolution, o.spp, o.fps, o.fov_deg, o.falloff, o.camera_given ? std::optional(o.camera) : std::nullopt,
        o.camera_xform_given ? std::optional(o.camera_xform) : std::nullopt, limits);
    settings.aovs = parse_aovs(o.aovs);
    // Only OpenEXR holds the layers: when no output is one, none is
    // accumulated. (The layers are part of the fingerprint of the outputs
    // that hold them only: render_fingerprints.)
    if (std::none_of(o.outputs.begin(), o.outputs.end(), [](const std::string& p) { return holds_layers(p); }))
        settings.aovs = AovSelection::none();
    if (o.frame_given && o.frames_given) throw input_error("give --frame (one frame) or --frames (a list), not both");
    ImageOptions image_options;
    image_options.float_exr = o.float_exr;
    image_options.compression = o.compression;
    image_options.display = o.display;
    image_options.view = o.view;

    std::vector<int> frames;
    if (o.frames_given) frames = frames_option(o.frames, limits.frames);
    // The flags are read; from here on the scene's diagnostics are part of
    // what the command reports.
    reached_scene = true;
    if (loaded.has_errors()) {
        loaded.print_diagnostics();
        return kExitBadInput;
    }
    if (!o.frames_given)
        frames = o.frame_given ? std::vector<int>{o.frame} : loaded.default_frames(o.fps, limits.frames);
    check_outputs(o, frames, image_options);

    std::optional<tbb::global_control> threads;
    if (o.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(o.threads));
    const std::unique_ptr<ShotRenderer> shot = make_shot(loaded, settings);
    loaded.print_diagnostics();

    // A single frame reports in JSON only when asked; a sequence as --progress says.
    const bool sequence = frames.size() > 1;
    const ProgressMode progress = sequence           ? progress_mode_named(o.progress)
                                  : o.progress == "json" ? ProgressMode::Json
                                                         : ProgressMode::None;
    const FrameJob job{
        .shot = *shot,
        .command = kCommand,
        .fingerprints = render_fingerprints(*shot, image_options, o.outputs, loaded.sources(), loaded.scene()),
        .stamp = o.stamp,
        .image_options = image_options,
        .outputs = o.outputs,
        .resume = o.resume,
        .quiet = o.quiet,
        .progress = progress,
        .threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency()};
    return render_frames(job, frames);
}

}  // namespace

int run_render(const RenderOptions& o, ShotScene& scene) {
    // The one place render's errors are reported: after what the scene's
    // load said, once the flags have been read (a flag at fault is reported
    // alone, as before the scene is looked at).
    bool reached_scene = false;
    try {
        return render(o, scene, reached_scene);
    } catch (const Error& e) {
        if (reached_scene) scene.print_diagnostics();
        return report_error(kCommand, e);
    }
}

}  // namespace peabody::cli
