// peabody: read, check, inspect and (later) render peabody environments.
//
// Options -> load (text -> scene description) -> pose -> output. Exit status:
// 0 success (warnings allowed), 2 bad input or usage, 1 anything else.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <fmt/format.h>
#include <iostream>

#include "core/inspect.h"
#include "core/loader.h"
#include "core/posing.h"
#include "core/psurf_file.h"
#include "core/version.h"

namespace {

using namespace peabody;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

struct SceneOptions {
    std::string scene;
    std::vector<std::string> include_dirs;
};

void add_scene_options(CLI::App* cmd, SceneOptions& opts) {
    cmd->add_option("scene", opts.scene, "The environment file (.env)")->required();
    // One folder per -I, so that `-I lib scene.env` leaves the scene alone.
    cmd->add_option("-I,--include-dir", opts.include_dirs,
                    "A folder to search for named files after the naming file's own folder (repeatable)")
        ->allow_extra_args(false);
}

LoadOptions load_options(const SceneOptions& opts) {
    LoadOptions lo;
    lo.search.include_dirs = opts.include_dirs;
    if (const char* path = std::getenv("PEABODY_PATH")) lo.search.peabody_path = split_search_path(path);
    return lo;
}

void print_diagnostics(const DiagnosticSink& sink, const SourceManager& sources) {
    std::string text = format_diagnostics(sink, sources);
    std::fwrite(text.data(), 1, text.size(), stderr);
}

int run_check(const SceneOptions& opts, bool warnings_are_errors) {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene(opts.scene, load_options(opts), sources, sink);
    print_diagnostics(sink, sources);
    size_t segments = 0, joints = 0;
    for (const Figure& f : scene.figures) {
        segments += f.segments.size();
        joints += f.joints.size();
    }
    std::string summary = fmt::format("{}: {} figure{}, {} segment{}, {} joint{}, {} psurf{}, {} motion{}; {} error{}, {} warning{}\n",
                                      opts.scene, scene.figures.size(), scene.figures.size() == 1 ? "" : "s", segments,
                                      segments == 1 ? "" : "s", joints, joints == 1 ? "" : "s", scene.psurfs.size(),
                                      scene.psurfs.size() == 1 ? "" : "s", scene.motions.size(),
                                      scene.motions.size() == 1 ? "" : "s", sink.error_count(),
                                      sink.error_count() == 1 ? "" : "s", sink.warning_count(),
                                      sink.warning_count() == 1 ? "" : "s");
    bool failed = sink.has_errors() || (warnings_are_errors && sink.warning_count() > 0);
    std::fputs(summary.c_str(), failed ? stderr : stdout);
    return failed ? kExitBadInput : kExitOk;
}

int run_inspect(const SceneOptions& opts, bool as_json) {
    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene(opts.scene, load_options(opts), sources, sink);
    print_diagnostics(sink, sources);
    if (sink.has_errors()) return kExitBadInput;
    PosedScene posed = pose_scene(scene);
    if (as_json)
        std::cout << inspect_json(scene, posed).dump(2) << "\n";
    else
        std::cout << inspect_text(scene, posed);
    return kExitOk;
}

int run_bps(const std::string& in, std::string out) {
    if (out.empty()) out = default_bps_path(in);
    SourceManager sources;
    DiagnosticSink sink;
    bool ok = write_bps_file(in, out, sources, sink);
    print_diagnostics(sink, sources);
    return ok && !sink.has_errors() ? kExitOk : kExitBadInput;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"peabody: renderer for the Peabody articulated-figure language of Jack"};
    app.set_version_flag("--version", std::string("peabody ") + kVersion);
    app.require_subcommand(1);

    SceneOptions check_opts;
    CLI::App* check = app.add_subcommand("check", "Read an environment and report every problem");
    add_scene_options(check, check_opts);
    bool werror = false;
    check->add_flag("--werror", werror, "Treat warnings as errors (exit status 2), e.g. for CI");

    SceneOptions inspect_opts;
    bool inspect_as_json = false;
    CLI::App* inspect = app.add_subcommand("inspect", "Print every figure posed: segments, sites, joints, lights");
    add_scene_options(inspect, inspect_opts);
    inspect->add_flag("--json", inspect_as_json, "Print one JSON object (schema: docs/inspect.md)");

    std::string bps_in, bps_out;
    CLI::App* bps = app.add_subcommand("bps", "Convert a text psurf (.pss) to a binary psurf (.bps)");
    bps->add_option("input", bps_in, "The text psurf")->required();
    bps->add_option("output", bps_out, "The binary psurf (default: the input's name with .bps)");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int code = app.exit(e);
        return code == 0 ? kExitOk : kExitBadInput;
    }
    try {
        if (*check) return run_check(check_opts, werror);
        if (*inspect) return run_inspect(inspect_opts, inspect_as_json);
        if (*bps) return run_bps(bps_in, bps_out);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "peabody: error: %s\n", e.what());
        return kExitFailure;
    }
    return kExitFailure;
}
