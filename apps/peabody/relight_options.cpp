// `peabody relight`'s options (docs/relight.md); the command is in the
// imaging module (imaging/relight_command.cpp).
#include "relight_command.h"

namespace peabody::cli {

CLI::App* add_relight_command(CLI::App& app, RelightCliOptions& o) {
    CLI::App* cmd = app.add_subcommand(
        "relight",
        "Change the lights' colours of rendered EXRs by recombining their layers, and make lighting studies");
    cmd->add_option("input", o.input, "A rendered EXR, or frame files with #### or %04d, e.g. out/shot.####.exr")
        ->required();
    cmd->add_option("--frames", o.frames,
                    "Frames of an input pattern: 1-120, 1-120:10, 1,5,9 or a mix (default: every file it matches)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("-o,--output", o.outputs,
                    "Image to write: .exr keeps every layer, .png (or any display-referred format) goes through the "
                    "display transform. #### or %04d is the frame number. Repeatable.")
        ->allow_extra_args(false);
    cmd->add_option("--light", o.lights,
                    "NAME=R,G,B sets a light's colour (NAME is its layer, e.g. key_bulb); NAME=off turns it and its "
                    "ambient off. Repeatable; the last for a light wins.")
        ->allow_extra_args(false);
    cmd->add_option("--ambient", o.ambient, "K or R,G,B: multiplies every light's ambient colour")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option(
           "--study", o.study,
           "A contact sheet of the lighting to write: each light alone, all, each --variant (and the --light lighting)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--variant", o.variants,
                    "A tile of the study: \"NAME: LIGHT=R,G,B LIGHT=off ambient=K ...\" (repeatable)")
        ->allow_extra_args(false);
    whole_number(
        cmd->add_option("--tile-width", o.tile_width, "Width of each study tile in pixels")->capture_default_str(), 1,
        8192);
    whole_number(cmd->add_option("--columns", o.columns,
                                 "Study tiles across (default: the number that makes the sheet nearest 16:9)"),
                 1, 10000);
    cmd->add_option("--display", o.display, "OpenColorIO display for display-referred outputs and the study")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--view", o.view, "OpenColorIO view (default: the display's default)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    add_limit_option(cmd, o.limit_overrides);
    cmd->add_flag("-q,--quiet", o.quiet, "Print only errors and warnings");
    cmd->callback([cmd, &o] {
        o.frames_given = cmd->count("--frames") > 0;
        o.ambient_given = cmd->count("--ambient") > 0;
    });
    return cmd;
}

}  // namespace peabody::cli
