// libFuzzer target: what `peabody render` does with a scene, through the
// library. The input is the parser target's (fuzz/scene_input.h); when it
// loads without errors and is small enough (kBudget), the scene is posed as
// written and at two times across its motions, the Embree scene is built
// from the first pose and moved to the others, the camera and the lights are
// chosen as a shot chooses them (render/shot_renderer.h), and each pose is
// rendered to a tiny film with every AOV, checked by render_checks.h. The
// poses are the fuzzer's own, not a shot's frames: a shot's automatic view
// poses up to 2000 frames, far more than one input may cost.
#include <tbb/global_control.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/error.h"
#include "core/loader.h"
#include "core/posing.h"
#include "core/units.h"
#include "fuzz_support.h"
#include "motion/animation.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/film.h"
#include "render/renderer.h"
#include "render/shot_camera.h"
#include "render/shot_renderer.h"
#include "render_checks.h"
#include "scene_input.h"

using namespace peabody;

// Called for every film rendered. Most mutations of a scene that loads break
// it, and the loader's error paths are new coverage to libFuzzer, so without
// help the corpus fills with inputs that never reach the renderer (the
// parser target's ground). scripts/fuzz names this function to
// -focus_function, which makes libFuzzer mutate mostly the inputs that call
// it. A C name, so that the flag needs no signature.
extern "C" __attribute__((noinline)) void peabody_fuzz_rendered_a_film() { asm volatile(""); }

namespace {

// What one input may ask of the renderer, so that each stays far below
// libFuzzer's -timeout=10 in an -O1 ASan build. Per psurf file the loader's
// limits refuse more (an error: nothing is rendered); over the whole scene
// the posed scene is measured before Embree sees it.
struct Budget {
    uint64_t faces = 4000;          // faces of all distinct psurfs
    uint64_t face_vertices = 16000; // their vertices
    uint64_t nodes = 16000;         // their nodes
    // Ear clipping a face of n vertices costs up to n^3 steps
    // (triangulate.h): the sum of n^2 over faces, two faces of 256 vertices.
    uint64_t face_vertices_squared = 2 * 256 * 256;
    size_t instances = 64;          // segments with a psurf
    size_t lights = 16;             // each a shadow packet per block
};
constexpr Budget kBudget;

// A film of 6x4 pixels: one 16-pixel tile, with 4x2 packet blocks that
// overhang its right edge.
constexpr int kWidth = 6, kHeight = 4;

// The folder the input's files are written to, made once per process.
std::optional<fuzz::ScratchFolder> g_scratch;
bool g_verbose = false;

// What puts the scene over the budget ("6000 faces, over 4000"), or nothing.
std::string over_budget(const Scene& scene, const Pose& pose) {
    std::set<const Psurf*> distinct;
    size_t instances = 0;
    for (const Figure& f : scene.figures)
        for (const Segment& s : f.segments)
            if (s.psurf) {
                ++instances;
                distinct.insert(s.psurf.get());
            }
    uint64_t faces = 0, vertices = 0, nodes = 0, squared = 0;
    for (const Psurf* p : distinct) {
        faces += p->face_count();
        vertices += p->face_vertices.size();
        nodes += p->nodes.size();
        for (size_t f = 0; f < p->face_count(); ++f) squared += uint64_t{p->face_size(f)} * p->face_size(f);
    }
    const std::pair<uint64_t, uint64_t> counts[] = {
        {instances, kBudget.instances}, {pose.lights.size(), kBudget.lights},   {faces, kBudget.faces},
        {vertices, kBudget.face_vertices}, {nodes, kBudget.nodes},              {squared, kBudget.face_vertices_squared}};
    const char* what[] = {"segments with a psurf", "lights", "faces", "face vertices", "nodes",
                          "as the sum of each face's vertices squared"};
    for (size_t i = 0; i < std::size(counts); ++i)
        if (counts[i].first > counts[i].second)
            return std::to_string(counts[i].first) + " " + what[i] + ", over " + std::to_string(counts[i].second);
    return {};
}

// The states rendered: the scene as written, then, with motions, a time
// inside their span and its end (where every motion has finished).
std::vector<SceneState> states_to_render(const Scene& scene, const Animation& animation) {
    std::vector<SceneState> states{initial_state(scene)};
    if (auto span = animation.span()) {
        auto [first, last] = *span;
        for (double t : {first + (last - first) * 0.37, last})
            if (std::isfinite(t)) states.push_back(animation.state_at(t));
    }
    return states;
}

// Renders one pose and checks the film; an extent error is the refusal
// `peabody render` reports for such a frame, not a failure.
void render_pose(const EmbreeScene& embree, const ShotCamera& choice, const Pose& pose,
                 const RenderSettings& settings) {
    if (choice.kind == ShotCamera::SceneCamera)
        PEABODY_FUZZ_CHECK(choice.index < pose.cameras.size(), "a camera of the first state is gone at a later time");
    const RenderCamera camera = choice.at(pose, kWidth, kHeight);
    const std::vector<RenderLight> lights = frame_lights(embree, camera);
    try {
        check_render_extent(embree, lights, camera);
    } catch (const Error& e) {
        if (g_verbose) std::fprintf(stderr, "render_fuzzer: refused: %s\n", e.what());
        return;
    }
    const Film film = render_image(embree, lights, camera, settings);
    peabody_fuzz_rendered_a_film();
    PEABODY_FUZZ_CHECK(film.width == kWidth && film.height == kHeight);
    const fuzz::ColourRange range = fuzz::colour_range(embree, lights, settings.falloff);
    fuzz::check_film(film, embree, lights, settings.spp, range);
    if (g_verbose) {
        size_t covered = 0;
        for (size_t p = 0; p < film.pixels(); ++p) covered += film.rgba[4 * p + 3] > 0;
        std::fprintf(stderr,
                     "render_fuzzer: rendered %dx%d, %d spp, %zu light%s, %zu of %zu pixels covered, colours up to "
                     "%g%s\n",
                     kWidth, kHeight, settings.spp, lights.size(), lights.size() == 1 ? "" : "s", covered,
                     film.pixels(), range.bound, range.non_negative ? ", none negative" : "");
    }
}

void render_scene(const Scene& scene) {
    const Animation animation(scene);
    const std::vector<SceneState> states = states_to_render(scene, animation);
    std::vector<Pose> poses;
    for (const SceneState& s : states) pose_scene(scene, s, poses.emplace_back(scene));
    if (const std::string over = over_budget(scene, poses.front()); !over.empty()) {
        if (g_verbose) std::fprintf(stderr, "render_fuzzer: over the budget (%s), not rendered\n", over.c_str());
        return;
    }

    // One thread: the image does not depend on the count (renderer.h), and
    // libFuzzer's process stays on one core.
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, 1);
    EmbreeScene embree(scene, poses.front());
    fuzz::check_embree_scene(embree, PoseView(scene, poses.front(), states.front()));

    // The camera as a shot chooses it (the settings name none: the first
    // camera of the scene); without one, the automatic view of the poses
    // rendered (a shot's takes every frame of the motions' span, up to 2000).
    ShotSettings shot;
    shot.width = kWidth;
    shot.height = kHeight;
    std::optional<ShotCamera> choice = choose_camera(shot, states.front().cameras, scene.path);
    if (!choice) {
        Imath::Box3d bounds = embree.world_bounds();
        for (size_t i = 1; i < poses.size(); ++i) {
            embree.update(poses[i]);
            bounds.extendBy(embree.world_bounds());
        }
        choice = view_of_bounds(bounds, shot);
    }

    for (size_t i = 0; i < poses.size(); ++i) {
        // (Framing the automatic view moved the instances through every pose.)
        embree.update(poses[i]);
        fuzz::check_embree_scene(embree, PoseView(scene, poses[i], states[i]));
        RenderSettings settings;
        settings.frame = static_cast<uint32_t>(i + 1);
        settings.aovs = AovSelection{};  // every layer
        // The middle pose takes two samples and the physical falloff, so
        // that sums over samples and the falloff's scale are checked too.
        settings.spp = i == 1 ? 2 : 1;
        settings.falloff = i == 1 ? Falloff::InverseSquare : Falloff::None;
        render_pose(embree, *choice, poses[i], settings);
    }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_scratch.emplace("render");
    g_verbose = fuzz::verbose_from_environment();
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const fuzz::SceneInput input =
        fuzz::place_input(std::string_view(reinterpret_cast<const char*>(data), size), *g_scratch);
    LoadOptions options = input.load_options();
    options.limits.psurf_faces = kBudget.faces;
    options.limits.psurf_face_vertices = kBudget.face_vertices;
    options.limits.psurf_nodes = kBudget.nodes;
    SourceManager sources;
    DiagnosticSink sink;
    const Scene scene = load_scene_text(input.main_path, std::string(input.files[0].text), options, sources, sink);
    fuzz::check_diagnostics(sink, sources);
    if (g_verbose) {
        std::fprintf(stderr, "%s", format_diagnostics(sink, sources).c_str());
        std::fprintf(stderr, "render_fuzzer: %zu files, %zu figures, %zu psurfs, %zu motions; %zu errors, %zu warnings\n",
                     input.files.size(), scene.figures.size(), scene.psurfs.size(), scene.motions.size(),
                     sink.error_count(), sink.warning_count());
    }
    if (!sink.has_errors()) render_scene(scene);
    return 0;
}
