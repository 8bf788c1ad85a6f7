// `peabody contact-sheet PATTERN [--frames LIST] -o SHEET [--mp4 MOVIE]`:
// every frame of a rendered sequence on one image, and optionally an MP4
// made by ffmpeg (docs/contact_sheet.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "cli_common.h"

namespace peabody::cli {

struct ContactSheetCliOptions {
    std::string pattern;  // frame files, with #### or %04d
    std::string frames;   // --frames list; unused unless frames_given
    std::string output;   // the sheet; empty: none
    std::string mp4;      // the movie; empty: none
    int columns = 0;      // 0: chosen for a sheet near 16:9
    int tile_width = 240;
    int gap = 8;
    bool no_labels = false;
    double fps = 24;
    std::string display, view;
    bool quiet = false;
    bool frames_given = false;  // even when empty
};

CLI::App* add_contact_sheet_command(CLI::App& app, ContactSheetCliOptions& o);
int run_contact_sheet(const ContactSheetCliOptions& o);

}  // namespace peabody::cli
