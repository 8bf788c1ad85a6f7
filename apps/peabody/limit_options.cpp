#include "limit_options.h"

#include <fmt/format.h>

#include <charconv>

#include "cli_common.h"
#include "core/error.h"
#include "core/suggest.h"

namespace peabody::cli {

namespace {

struct LimitSpec {
    const char* name;
    uint64_t Limits::*field;
    uint64_t ceiling;  // the most an override may ask for
    const char* bounds;
};

const LimitSpec kSpecs[] = {
    {"expression-depth", &Limits::expression_depth, kMaxSafeExpressionDepth,
     "levels in one expression's tree (operators, parentheses, minus signs)"},
    {"block-depth", &Limits::block_depth, kMaxSafeBlockDepth, "blocks nested inside blocks"},
    {"file-bytes", &Limits::file_bytes, uint64_t{1} << 40,
     "bytes in any one file read (environment, include, figure, psurf, ...)"},
    {"psurf-nodes", &Limits::psurf_nodes, UINT32_MAX, "nodes in one psurf file"},
    {"psurf-faces", &Limits::psurf_faces, UINT32_MAX - 1, "faces in one psurf file"},
    {"psurf-face-vertices", &Limits::psurf_face_vertices, UINT32_MAX,
     "face vertices summed over one psurf file's faces"},
    {"path-samples", &Limits::path_samples, uint64_t{1} << 32, "path samples summed over every path declared"},
    {"files-read", &Limits::files_read, uint64_t{1} << 32,
     "files read in one load, each include or figure, posture, motion group file counted every time"},
    {"vector-values", &Limits::vector_values, uint64_t{1} << 32,
     "values held by vectors, summed over every vector built (a vector variable counted each time it is used)"},
    {"resolution", &Limits::resolution, 1u << 20, "pixels along either side of an image"},
    {"pixels", &Limits::pixels, uint64_t{1} << 34, "pixels in one image (width x height)"},
    {"spp", &Limits::spp, kSppCeiling, "samples per pixel"},
    {"frames", &Limits::frames, INT32_MAX, "frames rendered by one run"},
};

// Applies one "NAME=VALUE"; throws an input Error saying why it cannot.
void apply_override(const std::string& text, Limits& limits) {
    const size_t eq = text.find('=');
    if (eq == std::string::npos)
        throw input_error(fmt::format("expected NAME=VALUE such as expression-depth=1000, not '{}'", text));
    const std::string name = text.substr(0, eq), value_text = text.substr(eq + 1);
    const LimitSpec* spec = nullptr;
    std::vector<std::string_view> names;
    for (const LimitSpec& s : kSpecs) {
        names.push_back(s.name);
        if (name == s.name) spec = &s;
    }
    if (!spec) {
        std::string known;
        for (std::string_view n : names) known += fmt::format("{}{}", known.empty() ? "" : " ", n);
        throw input_error(fmt::format("unknown limit '{}' (known: {}){}", name, known, did_you_mean(name, names)));
    }
    uint64_t value = 0;
    const char* end = value_text.data() + value_text.size();
    auto [ptr, ec] = std::from_chars(value_text.data(), end, value);
    if (value_text.empty() || ec != std::errc() || ptr != end || value == 0)
        throw input_error(
            fmt::format("limit {}: expected a whole number from 1 to {}, not '{}'", name, spec->ceiling, value_text));
    if (value > spec->ceiling)
        throw input_error(fmt::format("limit {}: {} is more than its ceiling {}", name, value, spec->ceiling));
    limits.*(spec->field) = value;
}

}  // namespace

void add_limit_option(CLI::App* cmd, std::vector<std::string>& overrides) {
    cmd->add_option("--limit", overrides,
                    "Change a limit, NAME=VALUE (repeatable); peabody limits lists them (docs/limits.md)")
        ->allow_extra_args(false)
        ->check(CLI::Validator(
            // CLI11 takes a validator's error as the text it returns.
            [](std::string& text) -> std::string {
                Limits scratch;
                try {
                    apply_override(text, scratch);
                } catch (const Error& e) {
                    return e.what();
                }
                return {};
            },
            "NAME=VALUE"));
}

Limits resolve_limits(const std::vector<std::string>& overrides) {
    Limits limits;
    for (const std::string& o : overrides) apply_override(o, limits);
    return limits;
}

InputLimits Limits::input() const {
    InputLimits in;
    in.expression_depth = static_cast<int>(expression_depth);  // ceilings keep both ints small
    in.block_depth = static_cast<int>(block_depth);
    in.file_bytes = file_bytes;
    in.psurf_nodes = psurf_nodes;
    in.psurf_faces = psurf_faces;
    in.psurf_face_vertices = psurf_face_vertices;
    in.path_samples = path_samples;
    in.files_read = files_read;
    in.vector_values = vector_values;
    return in;
}

std::string limits_table() {
    const Limits defaults;
    std::string out;
    for (const LimitSpec& s : kSpecs)
        out += fmt::format("{:<20} {:>12} {:>14}  {}\n", s.name, defaults.*(s.field), s.ceiling, s.bounds);
    return out;
}

std::vector<std::string> limit_names() {
    std::vector<std::string> names;
    for (const LimitSpec& s : kSpecs) names.push_back(s.name);
    return names;
}

CLI::Option* add_spp_option(CLI::App* cmd, int& spp) {
    const std::string help =
        fmt::format("Samples per pixel, 1 to the spp limit ({} by default), which --limit spp=N changes", Limits{}.spp);
    return whole_number(cmd->add_option("--spp", spp, help)->capture_default_str(), 1,
                        static_cast<long long>(kSppCeiling), "[1 - spp limit]");
}

}  // namespace peabody::cli
