// peabody: read, check, inspect and render peabody environments.
//
// Options -> load (text -> scene description) -> pose -> output. Exit status:
// 0 success (warnings allowed), 2 bad input or usage, 1 anything else.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <future>
#include <iostream>
#include <optional>

#include "bash_completion.h"
#include "cli_common.h"
#include "contact_sheet_command.h"
#include "fmt_command.h"
#include "core/inspect.h"
#include "core/loader.h"
#include "core/pose_view.h"
#include "core/posing.h"
#include "core/psurf_file.h"
#include "core/version.h"
#include "golden_command.h"
#include "imaging_module.h"
#include "motion/animation.h"
#include "motion/frame_list.h"
#include "parse_errors.h"
#include "posture_command.h"
#include "relight_command.h"
#include "render_command.h"
#include "shot_scene.h"

namespace {

using namespace peabody;
using namespace peabody::cli;

// "1 face", "2 faces".
std::string counted(size_t n, const char* word) { return fmt::format("{} {}{}", n, word, n == 1 ? "" : "s"); }

// The line check ends with, "WHAT: CONTENTS; N errors, M warnings", on
// standard output, or on standard error when the check fails; its status.
int check_summary(const std::string& what, const std::string& contents, const DiagnosticSink& sink,
                  bool warnings_are_errors) {
    const std::string summary = fmt::format("{}: {}; {}, {}\n", what, contents, counted(sink.error_count(), "error"),
                                            counted(sink.warning_count(), "warning"));
    const bool failed = sink.has_errors() || (warnings_are_errors && sink.warning_count() > 0);
    std::fputs(summary.c_str(), failed ? stderr : stdout);
    return failed ? kExitBadInput : kExitOk;
}

// `peabody check FILE.pss` (or .bps): the psurf read and checked as a
// segment's would be, on its own.
int run_check_psurf(const SceneOptions& opts, bool warnings_are_errors) {
    SourceManager sources;
    DiagnosticSink sink;
    PsurfSource source;
    std::shared_ptr<const Psurf> psurf =
        load_checked_psurf_file(opts.scene, sources, sink, SourceLoc{}, load_options(opts).limits, &source);
    print_diagnostics(sink, sources);
    std::string read = opts.scene;
    if (!source.path.empty() && source.path != opts.scene) read += fmt::format(" (read from {}, which is newer)", source.path);
    const std::string contents =
        psurf ? fmt::format("psurf, {}, {}", counted(psurf->nodes.size(), "node"), counted(psurf->face_count(), "face"))
              : std::string("psurf not read");
    return check_summary(read, contents, sink, warnings_are_errors);
}

int run_check(const SceneOptions& opts, bool warnings_are_errors) {
    if (is_psurf_file_name(opts.scene)) return run_check_psurf(opts, warnings_are_errors);
    SourceManager sources;
    DiagnosticSink sink;
    // A figure, posture or motion group file is checked on its own too.
    LoadOptions options = load_options(opts);
    options.file_on_its_own = true;
    Scene scene = load_scene(opts.scene, options, sources, sink);
    print_diagnostics(sink, sources);
    size_t segments = 0, joints = 0;
    for (const Figure& f : scene.figures) {
        segments += f.segments.size();
        joints += f.joints.size();
    }
    const std::string contents =
        fmt::format("{}, {}, {}, {}, {}", counted(scene.figures.size(), "figure"), counted(segments, "segment"),
                    counted(joints, "joint"), counted(scene.psurfs.size(), "psurf"), counted(scene.motions.size(), "motion"));
    return check_summary(opts.scene, contents, sink, warnings_are_errors);
}

struct InspectOptions {
    SceneOptions scene;
    bool json = false;
    std::optional<int> frame;
    std::optional<double> time;
    double fps = 24;
};

// Without --frame or --time: the description as written, no motion applied.
int run_inspect(const InspectOptions& o) {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene(o.scene.scene, load_options(o.scene), sources, sink);
    print_diagnostics(sink, sources);
    if (sink.has_errors()) return kExitBadInput;
    std::optional<double> t = o.time;
    if (o.frame) t = frame_time(*o.frame, o.fps);
    const SceneState state = t ? Animation(scene).state_at(*t) : initial_state(scene);
    Pose pose(scene);
    pose_scene(scene, state, pose);
    const PoseView view(scene, pose, state);
    if (o.json) {
        nlohmann::ordered_json j;
        if (t) {
            j["time"] = *t;
            if (o.frame) j["frame"] = *o.frame, j["fps"] = o.fps;
        }
        j.update(inspect_json(view));
        // A name in a file may hold any bytes; JSON needs UTF-8, so invalid
        // sequences become U+FFFD rather than an exception (found by fuzzing).
        std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    } else {
        if (t) std::cout << fmt::format("time {:.6f}\n", *t);
        std::cout << inspect_text(view);
    }
    return kExitOk;
}

struct BpsOptions {
    std::string input, output;
    std::vector<std::string> limit_overrides;
    bool quiet = false;
};

int run_bps(const BpsOptions& o) {
    const std::string out = o.output.empty() ? default_bps_path(o.input) : o.output;
    SourceManager sources;
    DiagnosticSink sink;
    BpsWritten written;
    bool ok = write_bps_file(o.input, out, sources, sink, resolve_limits(o.limit_overrides).input(), &written);
    print_diagnostics(sink, sources);
    if (written.write_failed) return kExitFailure;
    if (!ok || sink.has_errors()) return kExitBadInput;
    // As the other commands say what they wrote.
    if (!o.quiet)
        std::printf("wrote %s (%s, %s)\n", out.c_str(), counted(written.nodes, "node").c_str(),
                    counted(written.faces, "face").c_str());
    return kExitOk;
}

// `render`: the scene is read while the imaging module loads, on another
// thread, as each takes a large part of a second on a big scene
// (shot_scene.h). Errors in the scene are reported by the render command,
// after its flags are checked, as when it read the scene itself.
int run_render_while_loading(const RenderOptions& o) {
    std::future<const ImagingCommands*> imaging = std::async(std::launch::async, load_imaging_commands);
    std::optional<ShotScene> scene;
    try {
        scene.emplace(o.scene, o.camera_xform);
    } catch (const std::exception& e) {
        imaging.wait();
        return report_error("peabody render", as_error(e));
    }
    const ImagingCommands* commands = nullptr;
    try {
        commands = imaging.get();
    } catch (const Error&) {
        // The scene's own errors first, as they need fixing too.
        if (scene->has_errors()) scene->print_diagnostics();
        throw;
    }
    return commands->render(o, *scene);
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"peabody: renderer for the Peabody articulated-figure language of Jack"};
    app.set_version_flag("--version", std::string("peabody ") + kVersion);
    app.require_subcommand(1);

    SceneOptions check_opts;
    CLI::App* check = app.add_subcommand(
        "check",
        "Read an environment (or a figure, posture, motion group or psurf file on its own) and report every problem");
    add_scene_options(check, check_opts,
                      "The file to check: an environment (.env), or a figure (.fig), posture (.post), motion group "
                      "(.mgp) or psurf (.pss, .bps) file on its own");
    bool werror = false;
    check->add_flag("--werror", werror, "Treat warnings as errors (exit status 2), e.g. for CI");

    InspectOptions inspect_opts;
    CLI::App* inspect = app.add_subcommand("inspect", "Print every figure posed: segments, sites, joints, lights, cameras");
    add_scene_options(inspect, inspect_opts.scene);
    inspect->add_flag("--json", inspect_opts.json, "Print one JSON object (schema: docs/inspect.md)");
    add_moment_options(inspect, inspect_opts.frame, inspect_opts.time, inspect_opts.fps);

    BpsOptions bps_opts;
    CLI::App* bps = app.add_subcommand("bps", "Convert a text psurf (.pss) to a binary psurf (.bps)");
    bps->add_option("input", bps_opts.input, "The text psurf")->required();
    bps->add_option("output", bps_opts.output, "The binary psurf (default: the input's name with .bps)");
    add_limit_option(bps, bps_opts.limit_overrides);
    bps->add_flag("-q,--quiet", bps_opts.quiet, "Print only errors and warnings");

    CLI::App* limits = app.add_subcommand("limits", "Print every --limit: its name, default, ceiling and what it bounds");

    RenderOptions render_opts;
    CLI::App* render = add_render_command(app, render_opts);

    ContactSheetCliOptions sheet_opts;
    CLI::App* sheet = add_contact_sheet_command(app, sheet_opts);

    GoldenOptions golden_record_opts, golden_check_opts;
    const GoldenCommands golden = add_golden_command(app, golden_record_opts, golden_check_opts);

    RelightCliOptions relight_opts;
    CLI::App* relight = add_relight_command(app, relight_opts);

    FmtOptions fmt_opts;
    CLI::App* fmt_cmd = add_fmt_command(app, fmt_opts);

    PostureOptions posture_opts;
    CLI::App* posture = add_posture_command(app, posture_opts);

    std::string shell;
    CLI::App* completion = app.add_subcommand(
        "completion", "Print a shell completion script: `source <(peabody completion bash)` (packages install it)");
    one_of(completion->add_option("shell", shell, "The shell: bash")->required(), {"bash"});

    app.failure_message([render](const CLI::App* top, const CLI::Error& e) {
        // `render scene.env out.png`: the image name wants its -o.
        const bool left_over = dynamic_cast<const CLI::RequiredError*>(&e) || dynamic_cast<const CLI::ExtrasError*>(&e);
        return parse_error_message(*top, e, *render && left_over ? output_hint(*render) : std::string());
    });
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int code = app.exit(e);
        return code == 0 ? kExitOk : kExitBadInput;
    }
    try {
        if (*check) return run_check(check_opts, werror);
        if (*inspect) return run_inspect(inspect_opts);
        if (*bps) return run_bps(bps_opts);
        if (*limits) {
            std::fputs(fmt::format("{:<20} {:>12} {:>14}  {}\n{}", "limit", "default", "ceiling", "bounds",
                                   limits_table())
                           .c_str(),
                       stdout);
            return kExitOk;
        }
        if (*completion) {
            std::fputs(bash_completion_script(app).c_str(), stdout);
            return kExitOk;
        }
        if (*render || *sheet || *golden.record || *golden.check || *relight) {
            // Only these commands load the image libraries (imaging_module.h).
            if (*render) return run_render_while_loading(render_opts);
            const ImagingCommands* imaging = load_imaging_commands();
            if (*sheet) return imaging->contact_sheet(sheet_opts);
            if (*golden.record) return imaging->golden_record(golden_record_opts);
            if (*golden.check) return imaging->golden_check(golden_check_opts);
            return imaging->relight(relight_opts);
        }
        if (*fmt_cmd) return run_fmt(fmt_opts);
        if (*posture) return run_posture(posture_opts);
    } catch (const std::exception& e) {
        // What no command caught itself: running out of memory, a library's
        // exception.
        return report_error("peabody", as_error(e));
    }
    return kExitFailure;
}
