// What one run of peabody may be asked to do (docs/limits.md): the input
// limits of the core, and the render limits that keep a typo from asking
// for more memory or time than any machine has. Each can be raised (or
// lowered) with `--limit NAME=VALUE`, up to a hard ceiling.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "core/limits.h"

namespace peabody::cli {

// The most samples per pixel --limit spp= may allow: --spp is checked
// against it as it is parsed, and against the limit spp when it runs.
inline constexpr uint64_t kSppCeiling = uint64_t{1} << 24;

struct Limits {
    // The core's InputLimits, field for field (input() converts).
    uint64_t expression_depth = InputLimits{}.expression_depth;
    uint64_t block_depth = InputLimits{}.block_depth;
    uint64_t file_bytes = InputLimits{}.file_bytes;
    uint64_t psurf_nodes = InputLimits{}.psurf_nodes;
    uint64_t psurf_faces = InputLimits{}.psurf_faces;
    uint64_t psurf_face_vertices = InputLimits{}.psurf_face_vertices;
    uint64_t path_samples = InputLimits{}.path_samples;
    uint64_t files_read = InputLimits{}.files_read;
    uint64_t vector_values = InputLimits{}.vector_values;
    // Rendering.
    uint64_t resolution = 32768;          // pixels along either side
    uint64_t pixels = uint64_t{1} << 28;  // width * height; the film holds ~30 floats a pixel
    uint64_t spp = 65536;                 // samples per pixel
    uint64_t frames = 10'000'000;         // frames in one run (10 hours at 30 fps is about 1e6)

    InputLimits input() const;
};

// Adds `--limit NAME=VALUE` (repeatable) to `cmd`, validated as it is parsed.
void add_limit_option(CLI::App* cmd, std::vector<std::string>& overrides);

// The defaults with `overrides` applied, in order. Each was validated by the
// option; a bad one here throws an input Error with the message.
Limits resolve_limits(const std::vector<std::string>& overrides);

// One line per limit: name, default, ceiling and what it bounds.
std::string limits_table();

// The limits' names, in the order peabody limits lists them (what
// completion offers for --limit).
std::vector<std::string> limit_names();

// Adds `--spp`: samples per pixel, from 1 to the limit spp. --limit spp= may
// come after --spp on the line, so the option checks only the ceiling as it
// is parsed and the command checks the limit when it runs; --help gives the
// bound that counts, the limit.
CLI::Option* add_spp_option(CLI::App* cmd, int& spp);

}  // namespace peabody::cli
