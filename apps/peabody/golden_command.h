// `peabody golden record` and `peabody golden check`: golden-image tests of
// a scene's frames (docs/golden.md). Record renders the frames into a folder
// with a manifest of how; check renders them again exactly so, compares each
// with its reference under the manifest's three thresholds, prints a table,
// writes an HTML report with difference images of the failing frames, and
// exits 0 only when every frame passes.
#pragma once

#include <CLI/CLI.hpp>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.h"

namespace peabody::cli {

struct GoldenOptions {
    std::string scene;  // empty: the manifest's
    std::string dir;
    std::vector<std::string> include_dirs;
    std::vector<std::string> limit_overrides;
    int threads = 0;
    bool quiet = false;

    // record: settings (a re-record keeps the manifest's unless given)
    std::string frames;
    int frame = 1;
    std::string resolution = "960x540";
    int spp = 16;
    double fps = 24;
    std::string camera, camera_xform;
    double fov_deg = 0;
    std::string falloff = "none";
    bool float_exr = false;
    double value = 0, failing_fraction = 0, max_error = 0;
    std::vector<std::string> given;  // the long names of the flags given

    // check
    std::string report;  // empty: golden-report/<the folder's name>

    bool was_given(const std::string& flag) const {
        return std::find(given.begin(), given.end(), flag) != given.end();
    }
};

struct GoldenCommands {
    CLI::App* record = nullptr;
    CLI::App* check = nullptr;
};

GoldenCommands add_golden_command(CLI::App& app, GoldenOptions& record, GoldenOptions& check);
int run_golden_record(const GoldenOptions& o);
int run_golden_check(const GoldenOptions& o);

}  // namespace peabody::cli
