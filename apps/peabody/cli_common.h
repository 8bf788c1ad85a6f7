// What every peabody subcommand shares: exit codes, the scene and search
// options, and printing diagnostics.
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/error.h"
#include "core/loader.h"
#include "core/source.h"
#include "limit_options.h"

namespace peabody::cli {

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // anything but bad input: an image not written, a library error
constexpr int kExitBadInput = 2;  // bad input or usage

struct SceneOptions {
    std::string scene;
    std::vector<std::string> include_dirs;
    std::vector<std::string> limit_overrides;  // --limit NAME=VALUE, validated when parsed
};

// `scene`, what it says in --help, is the environment unless the command
// reads more (check).
void add_scene_options(CLI::App* cmd, SceneOptions& opts, const std::string& scene = "The environment file (.env)");

// Number options, checked as they are parsed: anything but a whole number
// from `lo` to `hi` (or a number, for real_number) is refused with
// "--spp: expected a whole number from 1 to 16777216, not '2.5'" (printed as
// "peabody render: error: ..."); "nan" and "inf" are never numbers in range.
// An option given again takes its last value, each value checked. Returns
// `option`, so that more settings can follow. `range`, when given, is what
// --help shows instead of "[lo - hi]": for a bound that is checked later
// (--spp against the limit spp).
CLI::Option* whole_number(CLI::Option* option, long long lo, long long hi, const std::string& range = {});
CLI::Option* real_number(CLI::Option* option, double lo, double hi);
// A string option given again takes its last value, like the numbers.
CLI::Option* last_wins(CLI::Option* option);

// An option (or positional) whose value is one of `choices`, shown in --help
// and offered by completion as "{a,b,c}"; another value is refused with
// "--progress: unknown value 'fancy' (known: auto, bar, json, none)", and
// the closest choice when one is close. The last value given counts.
CLI::Option* one_of(CLI::Option* option, const std::vector<std::string>& choices);
// An option whose value is a comma-separated list of `names` ("Z,N,albedo"),
// shown as "{a,b,c}[,...]"; an item not among them, nor among `also` (other
// spellings taken but not shown), is refused with "--aov: unknown NOUN
// 'normals' (known: ...)". The last value given counts.
CLI::Option* list_of(CLI::Option* option, const std::string& noun, const std::vector<std::string>& names,
                     const std::vector<std::string>& also = {});

// Every option of `cmd`, those of its option groups too (CLI11 lists only
// its own).
std::vector<const CLI::Option*> options_of(const CLI::App& cmd);

// The moment a command poses the scene at: `-f,--frame` (time FRAME/fps),
// `--time` (seconds; not with --frame) and `--fps` (only with --frame), as
// inspect and posture take them.
struct MomentOptions {
    CLI::Option* frame = nullptr;
    CLI::Option* time = nullptr;
};
MomentOptions add_moment_options(CLI::App* cmd, std::optional<int>& frame, std::optional<double>& time, double& fps);

LoadOptions load_options(const SceneOptions& opts);
Limits limits_of(const SceneOptions& opts);
void print_diagnostics(const DiagnosticSink& sink, const SourceManager& sources);

// Prints `e` on stderr as an error of `command` ("peabody render"): like a
// diagnostic in a file when it points into a text ("--frames:1:5: error:
// MESSAGE", the text and a caret), else "COMMAND: error: MESSAGE". Returns
// the exit status its kind stands for: kExitBadInput for ErrorKind::Input,
// else kExitFailure. The one way the commands show an Error (core/error.h).
int report_error(const std::string& command, const Error& e);

// Runs `body`, a command's work, as the one place that command's Errors are
// reported: returns what `body` returns, or, when it throws an Error,
// report_error's exit status.
template <class Body>
int run_reporting(const std::string& command, Body&& body) {
    try {
        return body();
    } catch (const Error& e) {
        return report_error(command, e);
    }
}

// Writes `text` to `path` atomically (write_file_atomic, which creates the
// missing folders). Throws an Error "cannot write 'PATH': REASON" when it
// cannot.
void write_output_file(const std::string& path, std::string_view text);

}  // namespace peabody::cli
