// `peabody contact-sheet`'s options (docs/contact_sheet.md); the command is
// in the imaging module (imaging/contact_sheet_command.cpp).
#include "contact_sheet_command.h"

namespace peabody::cli {

CLI::App* add_contact_sheet_command(CLI::App& app, ContactSheetCliOptions& o) {
    CLI::App* cmd =
        app.add_subcommand("contact-sheet", "Put the frames of a rendered sequence on one image, and make an MP4");
    cmd->add_option("pattern", o.pattern,
                    "The frame files, with #### or %04d for the frame number, e.g. out/shot.####.exr")
        ->required();
    cmd->add_option("--frames", o.frames,
                    "Frames: 1-120, 1-120:10, 1,5,9 or a mix (default: every file the pattern matches)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("-o,--output", o.output, "The sheet to write (.png, .jpg, .tif: display-referred)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--mp4", o.mp4, "Also encode the frames into this H.264 movie with ffmpeg, if it is installed")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    real_number(cmd->add_option("--fps", o.fps, "Frames per second of the movie")->capture_default_str(), 1e-3, 1000.0);
    whole_number(
        cmd->add_option("--columns", o.columns, "Tiles across (default: the number that makes the sheet nearest 16:9)"),
        1, 10000);
    whole_number(cmd->add_option("--tile-width", o.tile_width,
                                 "Width of each tile in pixels; the height follows the first frame")
                     ->capture_default_str(),
                 1, 8192);
    whole_number(cmd->add_option("--gap", o.gap, "Pixels between tiles and around the sheet")->capture_default_str(), 0,
                 1024);
    cmd->add_flag("--no-labels", o.no_labels, "Leave out the frame numbers under the tiles");
    cmd->add_option("--display", o.display, "OpenColorIO display for scene-linear frames (default: the config's)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--view", o.view, "OpenColorIO view (default: the display's default)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_flag("-q,--quiet", o.quiet, "Print only errors and warnings");
    cmd->callback([cmd, &o] { o.frames_given = cmd->count("--frames") > 0; });
    return cmd;
}

}  // namespace peabody::cli
