// `peabody render`'s options (docs/rendering.md). Only the options: the
// command itself is in the imaging module (imaging/render_command.cpp).
#include "render_command.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <limits>

#include "render/exr_compression.h"

namespace peabody::cli {

namespace {

// A name an image would have: a frame field, or an image format's extension.
bool looks_like_image(const std::string& arg) {
    if (arg.empty() || arg[0] == '-') return false;
    if (arg.find('#') != std::string::npos) return true;
    std::string ext = std::filesystem::path(arg).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    for (const char* known : {".exr", ".sxr", ".hdr", ".png", ".jpg", ".jpeg", ".tif", ".tiff", ".tga", ".bmp", ".webp",
                              ".gif", ".dpx", ".jp2", ".ppm", ".pfm"})
        if (ext == known) return true;
    return false;
}

}  // namespace

std::string output_hint(const CLI::App& render) {
    std::string flags;
    for (const std::string& arg : render.remaining(true))
        if (looks_like_image(arg)) flags += (flags.empty() ? "" : " ") + ("-o " + arg);
    return flags.empty() ? std::string() : " (did you mean " + flags + "?)";
}

CLI::App* add_render_command(CLI::App& app, RenderOptions& o) {
    CLI::App* cmd = app.add_subcommand("render", "Ray-trace the posed environment into images (EXR, PNG, ...)");
    add_scene_options(cmd, o.scene, "The environment (.env) to render, or a psurf (.pss, .bps) to render on its own");
    cmd->add_option("-o,--output", o.outputs,
                    "Image to write; the extension picks the format (.exr scene-linear with AOVs, .png display-referred, "
                    "any other OpenImageIO format). #### or %04d is the frame number. Repeatable.")
        ->required()
        ->allow_extra_args(false);
    last_wins(cmd->add_option("--res", o.resolution, "Resolution WIDTHxHEIGHT")->capture_default_str());
    add_spp_option(cmd, o.spp);
    whole_number(cmd->add_option("-t,--threads", o.threads, "Threads; 0 = all cores")->capture_default_str(), 0, 4096);
    // No default shown: without -f or --frames a scene with motions renders
    // its whole span, a still scene frame 1.
    whole_number(cmd->add_option("-f,--frame", o.frame,
                                 "Render only this frame (not with --frames): posed at time FRAME/fps; names the "
                                 "output and keys the sample pattern. Without -f or --frames: every frame the "
                                 "motions span, or frame 1 for a still scene"),
                 0, std::numeric_limits<int>::max());
    last_wins(cmd->add_option("--frames", o.frames,
                              "Frames to render (not with -f): 1-120, 1-120:10, 1,5,9 or a mix (default: every frame "
                              "the motions span, or frame 1 for a still scene)"));
    real_number(cmd->add_option("--fps", o.fps, "Frames per second: frame f is at time f/fps")->capture_default_str(),
                1e-3, 1e6);
    one_of(cmd->add_option("--progress", o.progress,
                           "Progress: auto (a bar on a terminal), bar, json (a line per frame), none")
               ->capture_default_str(),
           {"auto", "bar", "json", "none"});
    cmd->add_flag("--resume", o.resume,
                  "Skip frames whose every output already exists whole, rendered with the same settings from the same "
                  "scene files");
    cmd->add_option("--camera", o.camera, "Render through this camera of the scene (default: the first declared)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--camera-xform", o.camera_xform,
                    "Camera global transform as a peabody expression, e.g. \"xyz(-20deg,30deg,0deg)*trans(100cm,150cm,400cm)\"")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    real_number(
        cmd->add_option("--fov", o.fov_deg, "Vertical field of view in degrees (default: the camera's, else 40)"),
        0.001, 179.0);
    one_of(cmd->add_option("--falloff", o.falloff,
                           "Light falloff: none (Jack) or inverse-square (colour is the irradiance at 1 m)")
               ->capture_default_str(),
           {"none", "inverse-square"});
    cmd->add_flag("--float", o.float_exr, "Write EXR channels as 32-bit float instead of half");
    one_of(cmd->add_option("--compression", o.compression, "EXR compression")->capture_default_str(),
           std::vector<std::string>(kExrCompressions.begin(), kExrCompressions.end()));
    list_of(cmd->add_option("--aov", o.aovs,
                            "EXR layers besides RGBA, comma-separated: all, none, or any of the others")
                ->capture_default_str(),
            "layer", kAovNames, kAovOtherSpellings);
    cmd->add_option("--display", o.display, "OpenColorIO display for display-referred formats (default: the config's)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--view", o.view, "OpenColorIO view (default: the display's default)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_flag("-q,--quiet", o.quiet, "Print only errors and warnings");
    cmd->add_flag("--stamp", o.stamp,
                  "Record the date and the render time in each image (identical renders then differ in those bytes)");
    cmd->callback([cmd, &o] {
        o.camera_given = cmd->count("--camera") > 0;
        o.camera_xform_given = cmd->count("--camera-xform") > 0;
        o.frame_given = cmd->count("--frame") > 0;
        o.frames_given = cmd->count("--frames") > 0;
    });
    return cmd;
}

}  // namespace peabody::cli
