// `peabody relight INPUT -o OUTPUT [--light NAME=R,G,B|off]... [--ambient K]
// [--study SHEET [--variant "NAME: ..."]...]`: new images from rendered EXRs
// with their lights' colours changed, by recombining the light, ambient and
// unlit layers (docs/relight.md), and a contact sheet of lighting studies.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "cli_common.h"

namespace peabody::cli {

struct RelightCliOptions {
    std::string input;                  // one EXR, or frame files with #### or %04d
    std::string frames;                 // --frames list; unused unless frames_given
    std::vector<std::string> outputs;   // -o, each one file or a pattern
    std::vector<std::string> lights;    // --light NAME=R,G,B or NAME=off, in order
    std::string ambient;                // --ambient K or R,G,B; unused unless ambient_given
    std::string study;                  // the sheet; empty: none
    std::vector<std::string> variants;  // --variant "NAME: SETTING ..."
    int tile_width = 240;
    int columns = 0;  // 0: chosen for a sheet near 16:9
    std::string display, view;
    std::vector<std::string> limit_overrides;
    bool quiet = false;
    bool frames_given = false, ambient_given = false;  // even when empty
};

CLI::App* add_relight_command(CLI::App& app, RelightCliOptions& o);
int run_relight(const RelightCliOptions& o);

}  // namespace peabody::cli
