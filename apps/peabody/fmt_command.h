// `peabody fmt FILE [-o OUT | --in-place | --check]`: a peabody file printed
// back in canonical form, meaning and comments kept (docs/fmt.md).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "cli_common.h"

namespace peabody::cli {

struct FmtOptions {
    std::string file;
    std::string output;  // -o; empty: standard output
    bool in_place = false;
    bool check = false;
    std::vector<std::string> limit_overrides;
};

CLI::App* add_fmt_command(CLI::App& app, FmtOptions& opts);
int run_fmt(const FmtOptions& opts);

}  // namespace peabody::cli
