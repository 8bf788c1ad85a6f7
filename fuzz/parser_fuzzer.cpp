// libFuzzer target: the environment parser and loader (load_scene_text), with
// every file the environment names served from the fuzz input, then posing,
// motion evaluation, the frames a render would take, `inspect` output and
// diagnostic printing; and each file through the `peabody fmt` printer.
//
// Input format: fuzz/scene_input.h (a main environment, then further files
// each started by a line "#### NAME").
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/inspect.h"
#include "core/loader.h"
#include "core/parser.h"
#include "core/posing.h"
#include "core/printer.h"
#include "fuzz_support.h"
#include "motion/animation.h"
#include "motion/frame_list.h"
#include "scene_input.h"

using namespace peabody;

namespace {

// The folder the input's files are written to, made once per process.
std::optional<fuzz::ScratchFolder> g_scratch;
// PEABODY_FUZZ_VERBOSE=1: print each input's diagnostics (to see what a
// reproducer or a seed does).
bool g_verbose = false;

bool finite(const Transform& m) {
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            if (!std::isfinite(m[r][c])) return false;
    return true;
}

// docs/language.md: "results that are not finite numbers are errors". So a
// scene that loaded without errors holds finite transforms and values.
void check_finite(const Scene& scene) {
    auto where = [](const std::string& what, const std::string& name) { return what + " '" + name + "'"; };
    for (const Figure& f : scene.figures) {
        PEABODY_FUZZ_CHECK(finite(f.location), where("the location of figure", f.name));
        for (const Segment& s : f.segments)
            for (const Site& site : s.sites)
                PEABODY_FUZZ_CHECK(finite(site.location), where("the location of site", s.name + "." + site.name));
        for (const Joint& j : f.joints) {
            PEABODY_FUZZ_CHECK(finite(j.free_transform), where("the displacement of joint", j.name));
            for (double v : j.values) PEABODY_FUZZ_CHECK(std::isfinite(v), where("the displacement of joint", j.name));
        }
    }
    for (const Camera& c : scene.cameras) PEABODY_FUZZ_CHECK(finite(c.location), where("the location of camera", c.name));
    for (const Motion& m : scene.motions) {
        PEABODY_FUZZ_CHECK(finite(m.goal), where("the goal of motion", m.name));
        for (const JointGoal& g : m.joint_goals) {
            PEABODY_FUZZ_CHECK(finite(g.transform), where("a joint goal of motion", m.name));
            for (double v : g.values) PEABODY_FUZZ_CHECK(std::isfinite(v), where("a joint goal of motion", m.name));
        }
    }
}

// What `peabody fmt` promises (docs/fmt.md) of a file that parses: its
// canonical form parses without error, and printing that again changes
// nothing.
void check_fmt(std::string_view text) {
    SourceManager sources;
    DiagnosticSink sink;
    const uint32_t file = sources.add_file("fmt.env", std::string(text));
    ParsedFile parsed = parse_file(sources.file(file).text, sources.add_inclusion(file, InclusionKind::Root, {}), sink);
    if (sink.has_errors()) return;
    const std::string once = print_file(parsed);
    DiagnosticSink again_sink;
    const uint32_t again_file = sources.add_file("fmt-again.env", once);
    ParsedFile again =
        parse_file(sources.file(again_file).text, sources.add_inclusion(again_file, InclusionKind::Root, {}), again_sink);
    // The detail: the canonical form, and why it does not parse.
    PEABODY_FUZZ_CHECK(!again_sink.has_errors(), once + "\n" + format_diagnostics(again_sink, sources));
    PEABODY_FUZZ_CHECK(print_file(again) == once, once);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_scratch.emplace("parser");
    g_verbose = fuzz::verbose_from_environment();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const fuzz::SceneInput input =
        fuzz::place_input(std::string_view(reinterpret_cast<const char*>(data), size), *g_scratch);
    const std::vector<fuzz::InputFile>& files = input.files;

    for (const fuzz::InputFile& f : files) check_fmt(f.text);

    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene_text(input.main_path, std::string(files[0].text), input.load_options(), sources, sink);

    fuzz::check_diagnostics(sink, sources);
    if (g_verbose) {
        std::fprintf(stderr, "%s", format_diagnostics(sink, sources).c_str());
        std::fprintf(stderr, "parser_fuzzer: %zu files, %zu figures, %zu psurfs, %zu motions; %zu errors, %zu warnings\n",
                     files.size(), scene.figures.size(), scene.psurfs.size(), scene.motions.size(), sink.error_count(),
                     sink.warning_count());
    }
    for (const PsurfEntry& e : scene.psurfs)
        if (e.psurf) fuzz::check_psurf_invariants(*e.psurf);

    if (!sink.has_errors()) {
        check_finite(scene);
        // What `peabody inspect [--json]` and `peabody render` do with a scene
        // that loaded cleanly: pose it as written, print it, then pose it at
        // times across its motions. (The JSON is dumped as apps/peabody/main.cpp
        // dumps it: invalid UTF-8 in a name becomes U+FFFD.)
        // The same buffers for every time, as a sequence poses its frames.
        SceneState state = initial_state(scene);
        Pose pose(scene);
        pose_scene(scene, state, pose);
        (void)inspect_text(PoseView(scene, pose, state));
        (void)inspect_json(PoseView(scene, pose, state)).dump(2, ' ', false, nlohmann::json::error_handler_t::replace);
        Animation animation(scene);
        std::vector<double> times{0.0, -1.0};
        if (auto span = animation.span()) {
            auto [first, last] = *span;
            (void)frames_spanning(first, last, 24, 100000);  // `peabody render` without --frames
            times.insert(times.end(), {first, std::nextafter(first, -INFINITY), first + (last - first) * 0.37, last,
                                       last + 1});
        }
        for (double t : times) {
            if (!std::isfinite(t)) continue;
            animation.state_at(t, state);
            pose_scene(scene, state, pose);
            if (t == times.back()) (void)inspect_text(PoseView(scene, pose, state));
        }
    }
    return 0;
}
