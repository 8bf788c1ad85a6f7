// `peabody posture SCENE --figure NAME (--time T | --frame F [--fps FPS])
// [-o FILE]`: a figure's pose at a time, with the motions applied, written as
// a posture file (A.3.10, docs/posture.md).
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

#include "cli_common.h"

namespace peabody::cli {

struct PostureOptions {
    SceneOptions scene;
    std::string figure;
    std::optional<double> time;
    std::optional<int> frame;
    double fps = 24;
    std::string output;  // -o; empty: standard output
};

CLI::App* add_posture_command(CLI::App& app, PostureOptions& opts);
int run_posture(const PostureOptions& opts);

}  // namespace peabody::cli
