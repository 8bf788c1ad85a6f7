// `peabody completion bash`: a bash completion script made from the command
// line's own definitions, so it offers exactly the subcommands, flags and
// choices that peabody accepts. The installed script
// (share/bash-completion/completions/peabody) is this output, written at
// build time.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

namespace peabody::cli {

std::string bash_completion_script(CLI::App& app);

}  // namespace peabody::cli
