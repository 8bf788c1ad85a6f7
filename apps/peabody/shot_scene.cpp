#include "shot_scene.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <system_error>
#include <utility>

#include "core/error.h"
#include "core/expression_text.h"
#include "core/loader.h"
#include "core/psurf_file.h"
#include "motion/frame_list.h"

namespace peabody::cli {

namespace {

namespace fs = std::filesystem;

// The figure and segment that show a psurf on its own: named after its file
// ("arm.pss": arm) when that makes a name the language takes, else "part".
std::string part_name(const fs::path& psurf) {
    std::string name = psurf.stem().string();
    const bool plain = !name.empty() && !std::isdigit(static_cast<unsigned char>(name[0])) &&
                       std::all_of(name.begin(), name.end(), [](char c) {
                           return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
                       });
    return plain && !is_keyword(name) ? name : "part";
}

// The scene of `options.scene`: an environment, or a psurf on its own
// (`peabody render part.pss`), shown as the one segment of a figure at the
// origin, framed and lit as any scene without cameras and lights is.
Scene load_shot_scene(const SceneOptions& options, SourceManager& sources, DiagnosticSink& sink) {
    if (!is_psurf_file_name(options.scene)) return load_scene(options.scene, load_options(options), sources, sink);
    const fs::path path(options.scene);
    const std::string file = path.filename().string();
    std::error_code ec;
    // Its errors are the psurf's own: a file that cannot be read is said so
    // here, not in the text written for it.
    if (!fs::is_regular_file(path, ec) && !fs::is_regular_file(default_bps_path(options.scene), ec)) {
        const std::string message =
            fs::exists(path, ec)
                ? fmt::format("'{}' is not a file", options.scene)
                : fmt::format("cannot read '{}': {}", options.scene,
                              std::make_error_code(std::errc::no_such_file_or_directory).message());
        sink.file_error(options.scene, message);
        return Scene{};
    }
    if (file.find_first_of("\"\\\n") != std::string::npos) {
        sink.file_error(options.scene, "a psurf whose file name holds a quote, a backslash or a line break cannot be "
                                       "rendered on its own; rename it, or name it from an environment");
        return Scene{};
    }
    const std::string name = part_name(path);
    const std::string text = fmt::format(
        "figure {0} {{\n    segment {0} {{\n        psurf = \"{1}\";\n"
        "        site base->location = trans(0cm,0cm,0cm);\n    }}\n    root = {0}.base;\n}}\n",
        name, file);
    // Named beside the psurf, so that its name is found from the same folder.
    return load_scene_text((path.parent_path() / (file + ".env")).string(), text, load_options(options), sources,
                           sink);
}

}  // namespace

ShotScene::ShotScene(const SceneOptions& options, const std::string& camera_xform)
    : scene_(load_shot_scene(options, sources_, sink_)), psurf_on_its_own_(is_psurf_file_name(options.scene)) {
    if (!camera_xform.empty() && !sink_.has_errors())
        camera_transform_ = evaluate_transform_text("--camera-xform", camera_xform, sources_, sink_);
    if (!sink_.has_errors()) animation_.emplace(scene_);
}

std::vector<int> ShotScene::default_frames(double fps, size_t max_frames) const {
    FrameList frames = peabody::default_frames(*animation_, fps, max_frames);
    if (!frames.ok()) throw input_error(frames.error);
    return std::move(frames.frames);
}

void ShotScene::print_diagnostics() {
    if (printed_) return;
    printed_ = true;
    cli::print_diagnostics(sink_, sources_);
}

}  // namespace peabody::cli
