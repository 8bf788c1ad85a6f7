#include "cli_common.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string_view>

#include "core/file_io.h"
#include "core/suggest.h"

namespace peabody::cli {

void add_scene_options(CLI::App* cmd, SceneOptions& opts, const std::string& scene) {
    cmd->add_option("scene", opts.scene, scene)->required();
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

namespace {

// A bound as a person writes it: 1000000, not 1e+06; 0.001; 1e+30.
std::string bound_text(double v) {
    if (v == std::floor(v) && std::fabs(v) < 1e15) return fmt::format("{}", static_cast<long long>(v));
    return fmt::format("{}", v);
}

// The text without one leading '+', which from_chars does not take.
std::string_view unsigned_part(const std::string& text) {
    std::string_view s = text;
    if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);
    return s;
}

}  // namespace

CLI::Option* whole_number(CLI::Option* option, long long lo, long long hi, const std::string& range_shown) {
    const std::string range = range_shown.empty() ? fmt::format("[{} - {}]", lo, hi) : range_shown;
    return option
        ->check(CLI::Validator(
            [lo, hi](std::string& text) -> std::string {
                const std::string_view s = unsigned_part(text);
                long long v = 0;
                const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
                if (s.empty() || ec != std::errc() || end != s.data() + s.size() || v < lo || v > hi)
                    return fmt::format("expected a whole number from {} to {}, not '{}'", lo, hi, text);
                // CLI11 reads "010" as octal: what it converts is the number checked.
                text = std::to_string(v);
                return {};
            },
            range))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

CLI::Option* real_number(CLI::Option* option, double lo, double hi) {
    const std::string range = fmt::format("[{} - {}]", bound_text(lo), bound_text(hi));
    return option
        ->check(CLI::Validator(
            [lo, hi](std::string& text) -> std::string {
                const std::string_view s = unsigned_part(text);
                double v = 0;
                const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
                if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v) || v < lo ||
                    v > hi)
                    return fmt::format("expected a number from {} to {}, not '{}'", bound_text(lo), bound_text(hi),
                                       text);
                return {};
            },
            range))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
}

CLI::Option* last_wins(CLI::Option* option) { return option->multi_option_policy(CLI::MultiOptionPolicy::TakeLast); }

namespace {

std::string joined(const std::vector<std::string>& words, const char* between) {
    std::string s;
    for (const std::string& w : words) s += (s.empty() ? "" : between) + w;
    return s;
}

// "unknown NOUN 'WORD' (known: a, b, c)", and "; did you mean 'b'?" when one is close.
std::string unknown_word(const std::string& noun, const std::string& word, const std::vector<std::string>& known) {
    const std::string_view near = closest(word, std::vector<std::string_view>(known.begin(), known.end()));
    return fmt::format("unknown {} '{}' (known: {}){}", noun, word, joined(known, ", "),
                       near.empty() ? std::string() : fmt::format("; did you mean '{}'?", near));
}

}  // namespace

// CLI11's IsMember would say "fancy not in {auto,bar,json,none}"; the
// description is the same "{...}" that bash_completion.cpp reads the
// choices from.
CLI::Option* one_of(CLI::Option* option, const std::vector<std::string>& choices) {
    return last_wins(option->check(CLI::Validator(
        [choices](std::string& text) -> std::string {
            if (std::find(choices.begin(), choices.end(), text) != choices.end()) return {};
            return unknown_word("value", text, choices);
        },
        "{" + joined(choices, ",") + "}")));
}

CLI::Option* list_of(CLI::Option* option, const std::string& noun, const std::vector<std::string>& names,
                     const std::vector<std::string>& also) {
    return last_wins(option->check(CLI::Validator(
        [noun, names, also](std::string& text) -> std::string {
            // Split as std::getline does: "" holds no item, "Z," one.
            for (size_t start = 0; start < text.size();) {
                const size_t comma = std::min(text.find(',', start), text.size());
                const std::string item = text.substr(start, comma - start);
                if (std::find(names.begin(), names.end(), item) == names.end() &&
                    std::find(also.begin(), also.end(), item) == also.end())
                    return unknown_word(noun, item, names);
                start = comma + 1;
            }
            return {};
        },
        "{" + joined(names, ",") + "}[,...]")));
}

std::vector<const CLI::Option*> options_of(const CLI::App& cmd) {
    std::vector<const CLI::Option*> all = cmd.get_options();
    // Option groups are nameless subcommands.
    for (const CLI::App* group : cmd.get_subcommands([](const CLI::App* sub) { return sub->get_name().empty(); })) {
        const std::vector<const CLI::Option*> more = options_of(*group);
        all.insert(all.end(), more.begin(), more.end());
    }
    return all;
}

MomentOptions add_moment_options(CLI::App* cmd, std::optional<int>& frame, std::optional<double>& time, double& fps) {
    MomentOptions m;
    m.frame = whole_number(cmd->add_option("-f,--frame", frame, "Pose the motions at this frame's time, FRAME/fps"), 0,
                           std::numeric_limits<int>::max());
    m.time = real_number(cmd->add_option("--time", time, "Pose the motions at this time in seconds"), -1e9, 1e9)
                 ->excludes(m.frame);
    real_number(cmd->add_option("--fps", fps, "Frames per second for --frame")->capture_default_str(), 1e-3, 1e6)
        ->needs(m.frame);
    return m;
}

void print_diagnostics(const DiagnosticSink& sink, const SourceManager& sources) {
    std::string text = format_diagnostics(sink, sources);
    std::fwrite(text.data(), 1, text.size(), stderr);
}

int report_error(const std::string& command, const Error& e) {
    if (e.sources() && e.loc().valid()) {
        DiagnosticSink sink;
        sink.error(e.loc(), e.what());
        print_diagnostics(sink, *e.sources());
    } else {
        std::fprintf(stderr, "%s: error: %s\n", command.c_str(), e.what());
    }
    return e.kind() == ErrorKind::Input ? kExitBadInput : kExitFailure;
}

void write_output_file(const std::string& path, std::string_view text) {
    if (std::string e = write_file_atomic(path, text); !e.empty())
        throw Error(fmt::format("cannot write '{}': {}", path, e));
}

}  // namespace peabody::cli
