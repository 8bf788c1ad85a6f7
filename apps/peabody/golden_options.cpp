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
        cmd->add_option("--dir", o.dir, "The golden folder: manifest.json and the frames")->required();
        cmd->add_option("-I,--include-dir", o.include_dirs, "A folder to search for named files (repeatable)")
            ->allow_extra_args(false);
        add_limit_option(cmd, o.limit_overrides);
        cmd->add_option("-t,--threads", o.threads, "Threads; 0 = all cores (the pixels are the same)")
            ->capture_default_str()
            ->check(CLI::Range(0, 4096));
        cmd->add_flag("-q,--quiet", o.quiet, quiet);
    };

    GoldenCommands cmds;
    cmds.record = golden->add_subcommand("record", "Render frames into a golden folder with a manifest of the settings");
    common(cmds.record, rec, "Print only errors and warnings");
    CLI::App* r = cmds.record;
    CLI::Option* frame = r->add_option("-f,--frame", rec.frame, "One frame")->check(CLI::Range(0, std::numeric_limits<int>::max()));
    r->add_option("--frames", rec.frames, "Frames: 1-120, 1-120:10, 1,5,9 (default: the motions' span, else frame 1)")
        ->excludes(frame);
    r->add_option("--res", rec.resolution, "Resolution WIDTHxHEIGHT")->capture_default_str();
    r->add_option("--spp", rec.spp, "Samples per pixel")->capture_default_str()->check(CLI::PositiveNumber);
    r->add_option("--fps", rec.fps, "Frames per second")->capture_default_str()->check(finite_number())->check(CLI::Range(1e-3, 1e6));
    r->add_option("--camera", rec.camera, "A camera of the scene");
    r->add_option("--camera-xform", rec.camera_xform, "Camera global transform as a peabody expression");
    r->add_option("--fov", rec.fov_deg, "Vertical field of view in degrees")->check(finite_number())->check(CLI::Range(0.001, 179.0));
    r->add_option("--falloff", rec.falloff, "Light falloff: none or inverse-square")->check(CLI::IsMember({"none", "inverse-square"}));
    r->add_flag("--float", rec.float_exr, "Store 32-bit float frames instead of half");
    r->add_option("--value", rec.value, "Threshold: a pixel fails when a channel differs by more (default 0.001)")
        ->check(finite_number())->check(CLI::Range(0.0, 1e30));
    r->add_option("--failing-fraction", rec.failing_fraction,
                  "Threshold: the fraction of pixels allowed to fail (default 0.001)")
        ->check(finite_number())->check(CLI::Range(0.0, 1.0));
    r->add_option("--max-error", rec.max_error,
                  "Threshold: no channel may differ by more (default: value + max(brightest, 1) / spp)")
        ->check(finite_number())->check(CLI::Range(0.0, 1e30));
    r->callback([r, &rec] {
        for (const char* flag : {"--frame", "--frames", "--res", "--spp", "--fps", "--camera", "--camera-xform", "--fov",
                                 "--falloff", "--float", "--value", "--failing-fraction", "--max-error"})
            if (r->count(flag) > 0) rec.given.push_back(flag);
    });

    cmds.check = golden->add_subcommand("check", "Render a golden folder's frames again and compare them with it");
    common(cmds.check, chk, "Leave out the notes (recorded by another version, from another scene); the table stays");
    cmds.check->add_option("--report", chk.report,
                           "Folder for the HTML report and the failing frames' images (default: golden-report/<folder name>)");
    return cmds;
}

}  // namespace peabody::cli
