#include "cli_common.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace peabody::cli {

void add_scene_options(CLI::App* cmd, SceneOptions& opts) {
    cmd->add_option("scene", opts.scene, "The environment file (.env)")->required();
    // One folder per -I, so that `-I lib scene.env` leaves the scene alone.
    cmd->add_option("-I,--include-dir", opts.include_dirs,
                    "A folder to search for named files after the naming file's own folder (repeatable)")
        ->allow_extra_args(false);
    add_limit_option(cmd, opts.limit_overrides);
}

Limits limits_of(const SceneOptions& opts) { return resolve_limits(opts.limit_overrides); }

LoadOptions load_options(const SceneOptions& opts) {
    LoadOptions lo;
    lo.limits = limits_of(opts).input();
    lo.search.include_dirs = opts.include_dirs;
    if (const char* path = std::getenv("PEABODY_PATH")) lo.search.peabody_path = split_search_path(path);
    return lo;
}

CLI::Validator finite_number() {
    return CLI::Validator(
        [](std::string& text) -> std::string {
            char* end = nullptr;
            const double v = std::strtod(text.c_str(), &end);
            const bool whole = !text.empty() && end && *end == '\0';
            return !whole || std::isnan(v) ? "a number is needed, not '" + text + "'" : std::string();
        },
        "");
}

void print_diagnostics(const DiagnosticSink& sink, const SourceManager& sources) {
    std::string text = format_diagnostics(sink, sources);
    std::fwrite(text.data(), 1, text.size(), stderr);
}

void print_option_error(const std::string& option, const std::string& text, size_t offset, const std::string& message) {
    SourceManager sources;
    DiagnosticSink sink;
    const uint32_t file = sources.add_file(option, text);
    const uint32_t inclusion = sources.add_inclusion(file, InclusionKind::Root, SourceLoc{});
    sink.error(SourceLoc{inclusion, static_cast<uint32_t>(offset)}, message);
    print_diagnostics(sink, sources);
}

}  // namespace peabody::cli
