// `peabody golden record` and `check`'s options (docs/golden.md); the
// commands are in the imaging module (imaging/golden_command.cpp).
#include "golden_command.h"

#include <limits>

namespace peabody::cli {

GoldenCommands add_golden_command(CLI::App& app, GoldenOptions& rec, GoldenOptions& chk) {
    CLI::App* golden = app.add_subcommand("golden", "Golden-image tests: record a scene's frames, check renders against them");
    golden->require_subcommand(1);
    auto common = [](CLI::App* cmd, GoldenOptions& o, const char* quiet) {
        cmd->add_option("scene", o.scene, "The environment (default: the manifest's scene)");
        last_wins(cmd->add_option("--dir", o.dir, "The golden folder: manifest.json and the frames"))->required();
        cmd->add_option("-I,--include-dir", o.include_dirs, "A folder to search for named files (repeatable)")
            ->allow_extra_args(false);
        add_limit_option(cmd, o.limit_overrides);
        whole_number(cmd->add_option("-t,--threads", o.threads, "Threads; 0 = all cores (the pixels are the same)")
                         ->capture_default_str(),
                     0, 4096);
        cmd->add_flag("-q,--quiet", o.quiet, quiet);
    };

    GoldenCommands cmds;
    cmds.record = golden->add_subcommand("record", "Render frames into a golden folder with a manifest of the settings");
    common(cmds.record, rec, "Print only errors and warnings");
    CLI::App* r = cmds.record;
    CLI::Option* frame =
        whole_number(r->add_option("-f,--frame", rec.frame, "One frame"), 0, std::numeric_limits<int>::max());
    last_wins(r->add_option("--frames", rec.frames,
                            "Frames: 1-120, 1-120:10, 1,5,9 (default: the motions' span, else frame 1)"))
        ->excludes(frame);
    last_wins(r->add_option("--res", rec.resolution, "Resolution WIDTHxHEIGHT")->capture_default_str());
    add_spp_option(r, rec.spp);
    real_number(r->add_option("--fps", rec.fps, "Frames per second")->capture_default_str(), 1e-3, 1e6);
    last_wins(r->add_option("--camera", rec.camera, "A camera of the scene"));
    last_wins(r->add_option("--camera-xform", rec.camera_xform, "Camera global transform as a peabody expression"));
    real_number(r->add_option("--fov", rec.fov_deg, "Vertical field of view in degrees"), 0.001, 179.0);
    one_of(r->add_option("--falloff", rec.falloff, "Light falloff: none or inverse-square"), {"none", "inverse-square"});
    r->add_flag("--float", rec.float_exr, "Store 32-bit float frames instead of half");
    real_number(
        r->add_option("--value", rec.value, "Threshold: a pixel fails when a channel differs by more (default 0.001)"),
        0.0, 1e30);
    real_number(r->add_option("--failing-fraction", rec.failing_fraction,
                              "Threshold: the fraction of pixels allowed to fail (default 0.001)"),
                0.0, 1.0);
    real_number(r->add_option("--max-error", rec.max_error,
                              "Threshold: no channel may differ by more (default: value + max(brightest, 1) / spp)"),
                0.0, 1e30);
    r->callback([r, &rec] {
        for (const char* flag : {"--frame", "--frames", "--res", "--spp", "--fps", "--camera", "--camera-xform", "--fov",
                                 "--falloff", "--float", "--value", "--failing-fraction", "--max-error"})
            if (r->count(flag) > 0) rec.given.push_back(flag);
    });

    cmds.check = golden->add_subcommand("check", "Render a golden folder's frames again and compare them with it");
    common(cmds.check, chk, "Leave out the notes (another scene rendered than the one recorded); the rule line and the table stay");
    last_wins(cmds.check->add_option(
        "--report", chk.report,
        "Folder for the HTML report and the failing frames' images (default: golden-report/<folder name>)"));
    return cmds;
}

}  // namespace peabody::cli
