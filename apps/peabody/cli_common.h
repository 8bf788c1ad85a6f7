// What every peabody subcommand shares: exit codes, the scene and search
// options, and printing diagnostics.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "core/diagnostics.h"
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

void add_scene_options(CLI::App* cmd, SceneOptions& opts);

// Refuses "nan" (which passes CLI::Range, as every comparison with it is
// false); "inf" is refused by the ranges themselves.
CLI::Validator finite_number();
LoadOptions load_options(const SceneOptions& opts);
Limits limits_of(const SceneOptions& opts);
void print_diagnostics(const DiagnosticSink& sink, const SourceManager& sources);

// An error in the text of a command-line option, printed like one in a file:
// "--frames:1:5: error: MESSAGE", the text, and a caret under byte `offset`.
void print_option_error(const std::string& option, const std::string& text, size_t offset, const std::string& message);

}  // namespace peabody::cli
