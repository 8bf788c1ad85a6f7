#include "posture_command.h"

#include <cstdio>

#include <fmt/format.h>

#include "core/file_io.h"
#include "core/pose_view.h"
#include "core/posing.h"
#include "core/posture_capture.h"
#include "core/printer.h"
#include "core/suggest.h"
#include "core/version.h"
#include "motion/animation.h"
#include "motion/frame_list.h"

namespace peabody::cli {

CLI::App* add_posture_command(CLI::App& app, PostureOptions& o) {
    CLI::App* cmd = app.add_subcommand("posture", "Write a figure's pose at a time as a posture file (.post)");
    add_scene_options(cmd, o.scene);
    last_wins(cmd->add_option("--figure", o.figure, "The figure whose pose to write"))->required();
    const MomentOptions moment = add_moment_options(cmd, o.frame, o.time, o.fps);
    // Exactly one of --time and --frame: a posture is of one moment.
    // Its description words the error when neither is given ("give the
    // moment to capture: --time or -f,--frame", parse_errors.h).
    auto* when = cmd->add_option_group("when", "The moment to capture");
    when->add_option(moment.time);
    when->add_option(moment.frame);
    when->require_option(1);
    last_wins(cmd->add_option("-o,--output", o.output,
                              "Write the posture to this file (atomically) instead of standard output"));
    return cmd;
}

int run_posture(const PostureOptions& o) {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene(o.scene.scene, load_options(o.scene), sources, sink);
    if (sink.has_errors()) {
        print_diagnostics(sink, sources);
        return kExitBadInput;
    }
    const Figure* figure = scene.find_figure(o.figure);
    if (!figure) {
        std::string names;
        for (const Figure& f : scene.figures) names += (names.empty() ? "" : ", ") + f.name;
        sink.file_error(o.scene.scene, fmt::format("no figure '{}' in the scene (figures: {}){}", o.figure,
                                                   names.empty() ? "none" : names,
                                                   did_you_mean_name(o.figure, scene.figures)));
        print_diagnostics(sink, sources);
        return kExitBadInput;
    }
    const size_t index = scene.figure_index.at(o.figure);
    const double t = o.frame ? frame_time(*o.frame, o.fps) : *o.time;
    const SceneState state = Animation(scene).state_at(t);
    Pose pose(scene);
    pose_scene(scene, state, pose);

    const std::string when =
        o.frame ? fmt::format("{}sec (frame {} at {} fps)", t, *o.frame, o.fps) : fmt::format("{}sec", t);
    const std::vector<std::string> header{
        fmt::format("Posture of figure {} at {} in {}, written by peabody {}.", o.figure, when, o.scene.scene, kVersion),
        "Names are relative to the figure (A.3.10); in a figure block, posture [\"FILE.post\"] NAME; reads it."};
    ParsedFile posture = capture_posture(PoseView(scene, pose, state), index, t, header, sink);
    print_diagnostics(sink, sources);
    const std::string text = print_file(posture);
    if (o.output.empty()) {
        std::fwrite(text.data(), 1, text.size(), stdout);
        return std::fflush(stdout) == 0 ? kExitOk : kExitFailure;
    }
    try {
        write_output_file(o.output, text);
    } catch (const Error& e) {
        return report_error("peabody posture", e);
    }
    return kExitOk;
}

}  // namespace peabody::cli
