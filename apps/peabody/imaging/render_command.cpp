#include "render_command.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/expression_text.h"
#include "core/file_io.h"
#include "core/posing.h"
#include "core/psurf_bps.h"
#include "core/suggest.h"
#include "core/units.h"
#include "core/version.h"
#include "frame_loop.h"
#include "motion/animation.h"
#include "motion/frame_list.h"
#include "progress.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/image_output.h"
#include "render/output_names.h"
#include "render/renderer.h"

namespace peabody::cli {

namespace {

struct UsageError {
    std::string message;
};

// Limits (--limit resolution=, pixels=) keep a typo from asking for more
// memory than any machine has.
std::pair<int, int> parse_resolution(const std::string& text, const Limits& limits) {
    long long w = 0, h = 0;
    char x = 0, rest = 0;
    std::istringstream in(text);
    if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> rest))
        throw UsageError{fmt::format("--res: expected WIDTHxHEIGHT such as 1920x1080, not '{}'", text)};
    const auto side = static_cast<long long>(limits.resolution);
    if (w < 1 || h < 1 || w > side || h > side)
        throw UsageError{fmt::format("--res {}: each side must be 1 to {} pixels (the limit resolution)", text, side)};
    if (static_cast<uint64_t>(w) * static_cast<uint64_t>(h) > limits.pixels)
        throw UsageError{fmt::format("--res {}: the image has {} pixels, more than {} (the limit pixels)", text,
                                     w * h, limits.pixels)};
    return {static_cast<int>(w), static_cast<int>(h)};
}

AovSelection parse_aovs(const std::string& text) {
    AovSelection sel = AovSelection::none();
    std::stringstream in(text);
    std::string item;
    while (std::getline(in, item, ',')) {
        if (item == "all") sel = AovSelection{};
        else if (item == "none") sel = AovSelection::none();
        else if (item == "Z") sel.z = true;
        else if (item == "N") sel.normal = true;
        else if (item == "albedo") sel.albedo = true;
        else if (item == "ids" || item == "segment_id" || item == "figure_id") sel.ids = true;
        else if (item == "ambient") sel.ambient = true;
        else if (item == "unlit") sel.unlit = true;
        else if (item == "lights" || item == "light") sel.lights = true;
        else  // refused as the option was parsed (list_of); kept for callers that skip it
            throw UsageError{fmt::format("--aov: unknown layer '{}'", item)};
    }
    return sel;
}

std::string cameras_list(const SceneState& state) {
    std::string s;
    for (const PosedCamera& c : state.cameras) s += (s.empty() ? "" : ", ") + c.name;
    return s.empty() ? "the scene has no camera" : "cameras: " + s;
}

// 64-bit FNV-1a over parts, each prefixed by its length so that no two
// different lists of parts run together into the same bytes.
class Digest {
public:
    Digest& add(std::string_view part) {
        const std::string length = fmt::format("{}:", part.size());
        bytes(length);
        bytes(part);
        return *this;
    }
    std::string hex() const { return fmt::format("{:016x}", hash_); }

private:
    void bytes(std::string_view s) {
        for (unsigned char c : s) hash_ = (hash_ ^ c) * 0x100000001b3ULL;
    }
    uint64_t hash_ = 0xcbf29ce484222325ULL;
};

// What a frame's files depend on besides the frame number (docs/rendering.md
// "--resume"): this peabody, every setting that changes their bytes (for
// PNGs and other display-referred files also the display, the view and the
// OpenColorIO config, by content), the camera as chosen (a fixed or automatic view by its transform), and the
// content of every file the scene read: the text of each environment,
// include, figure, posture, motion group and text psurf in the order read,
// and every psurf as loaded (binary ones too). Paths are left out, so that
// the same files give the same fingerprint wherever they are (a farm's
// nodes). Threads, progress and --stamp change no pixel and are left out.
std::string render_fingerprint(const RenderOptions& o, int width, int height, const AovSelection& aovs,
                               const FrameCamera& camera, const SourceManager& sources, const Scene& scene) {
    Digest d;
    d.add(kVersion);
    d.add(fmt::format("res {}x{} spp {} fps {} falloff {}", width, height, o.spp, o.fps, o.falloff));
    d.add(fmt::format("aovs {}{}{}{}{}{}{}", aovs.z, aovs.normal, aovs.albedo, aovs.ids, aovs.ambient, aovs.unlit,
                      aovs.lights));
    d.add(fmt::format("float {} compression {}", o.float_exr, o.compression));
    // The display transform changes display-referred files only. Its config
    // counts by content, so that nodes mounting it at different paths agree.
    if (std::any_of(o.outputs.begin(), o.outputs.end(),
                    [](const std::string& p) { return !is_scene_linear_format(p); })) {
        d.add(fmt::format("display {} view {}", o.display, o.view));
        std::string config = "built-in";
        if (const char* ocio = std::getenv("OCIO")) {
            auto read = read_file(ocio);
            config = std::holds_alternative<std::string>(read) ? std::get<std::string>(read)
                                                               : fmt::format("unread {}", ocio);
        }
        d.add(config);
    }
    std::string view =
        fmt::format("camera {} {} {} fov {}", static_cast<int>(camera.kind), camera.index, camera.name, camera.fov);
    if (camera.kind == FrameCamera::Fixed)
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) view += fmt::format(" {}", camera.fixed[r][c]);
    d.add(view);
    std::vector<bool> seen;
    for (size_t i = 0; i < sources.inclusion_count(); ++i) {
        const uint32_t file = sources.inclusion(static_cast<uint32_t>(i)).file;
        if (file >= seen.size()) seen.resize(file + 1, false);
        if (seen[file]) continue;
        seen[file] = true;
        d.add(sources.file(file).text);
    }
    for (const PsurfEntry& p : scene.psurfs) d.add(p.psurf ? encode_bps(*p.psurf) : std::string());
    return d.hex();
}

}  // namespace

int run_render(const RenderOptions& o) {
    int width = 0, height = 0;
    AovSelection aovs;
    const Limits limits = limits_of(o.scene);
    try {
        std::tie(width, height) = parse_resolution(o.resolution, limits);
        if (static_cast<uint64_t>(o.spp) > limits.spp)
            throw UsageError{fmt::format("--spp {}: more than {} samples per pixel (the limit spp)", o.spp, limits.spp)};
        aovs = parse_aovs(o.aovs);
    } catch (const UsageError& e) {
        std::fprintf(stderr, "peabody render: error: %s\n", e.message.c_str());
        return kExitBadInput;
    }
    if (o.camera_given && o.camera.empty()) {
        std::fprintf(stderr, "peabody render: error: --camera needs the name of a camera declared in the scene\n");
        return kExitBadInput;
    }
    if (o.camera_xform_given && o.camera_xform.empty()) {
        std::fprintf(stderr, "peabody render: error: --camera-xform needs a transform, such as \"trans(0cm,150cm,400cm)\"\n");
        return kExitBadInput;
    }
    if (o.frame_given && o.frames_given) {
        std::fprintf(stderr, "peabody render: error: give --frame (one frame) or --frames (a list), not both\n");
        return kExitBadInput;
    }
    ImageOptions image_options;
    image_options.float_exr = o.float_exr;
    image_options.compression = o.compression;
    image_options.display = o.display;
    image_options.view = o.view;

    SourceManager sources;
    DiagnosticSink sink;
    FrameList frames;
    if (o.frames_given) {
        frames = parse_frame_list(o.frames, limits.frames);
        if (!frames.ok()) {
            print_option_error("--frames", o.frames, frames.error_offset, frames.error);
            return kExitBadInput;
        }
    }
    Scene scene = load_scene(o.scene.scene, load_options(o.scene), sources, sink);
    std::optional<Transform> xform;
    if (!o.camera_xform.empty() && !sink.has_errors())
        xform = evaluate_transform_text("--camera-xform", o.camera_xform, sources, sink);
    if (sink.has_errors()) {
        print_diagnostics(sink, sources);
        return kExitBadInput;
    }
    const Animation animation(scene);
    if (!o.frames_given) {
        if (o.frame_given || !animation.span()) frames.frames = {o.frame};
        else frames = frames_spanning(animation.span()->first, animation.span()->second, o.fps, limits.frames);
        if (!frames.ok()) {
            print_diagnostics(sink, sources);
            std::fprintf(stderr, "peabody render: error: %s\n", frames.error.c_str());
            return kExitBadInput;
        }
    }
    const bool sequence = frames.frames.size() > 1;

    // Every output name is checked before a long render, not after it.
    for (const std::string& pattern : o.outputs) {
        if (sequence && !has_frame_field(pattern)) {
            print_diagnostics(sink, sources);
            std::fprintf(stderr,
                         "peabody render: error: -o %s names one file for %zu frames (%s); put #### or %%04d in it for "
                         "the frame number, or render one frame with --frame\n",
                         pattern.c_str(), frames.frames.size(), frames_text(frames.frames).c_str());
            return kExitBadInput;
        }
        std::string problem = check_image_output(expand_frame_pattern(pattern, frames.frames.front()), image_options);
        if (!problem.empty()) {
            print_diagnostics(sink, sources);
            std::fprintf(stderr, "peabody render: error: %s\n", problem.c_str());
            return kExitBadInput;
        }
    }

    const SceneState first_state = animation.state_at(frame_time(frames.frames.front(), o.fps));
    // The camera: a scene camera posed per frame, a fixed transform, or
    // (without either) the automatic view, aimed once the Embree scene exists.
    FrameCamera choice;
    bool automatic = false;
    if (xform) {
        choice.kind = FrameCamera::Fixed;
        choice.fixed = *xform;
        choice.name = "command line";
    } else if (!o.camera.empty() || !first_state.cameras.empty()) {
        const std::string wanted = o.camera.empty() ? first_state.cameras.front().name : o.camera;
        auto it = std::find_if(first_state.cameras.begin(), first_state.cameras.end(),
                               [&](const PosedCamera& c) { return c.name == wanted; });
        if (it == first_state.cameras.end()) {
            print_diagnostics(sink, sources);
            std::fprintf(stderr, "peabody render: error: --camera: no camera '%s' in %s (%s)%s\n", o.camera.c_str(),
                         o.scene.scene.c_str(), cameras_list(first_state).c_str(),
                         did_you_mean_name(o.camera, first_state.cameras).c_str());
            return kExitBadInput;
        }
        choice.kind = FrameCamera::SceneCamera;
        choice.index = static_cast<size_t>(it - first_state.cameras.begin());
        choice.name = it->name;
    } else {
        automatic = true;
    }
    choice.fov = o.fov_deg > 0                              ? o.fov_deg * kDegree
                 : choice.kind == FrameCamera::SceneCamera ? first_state.cameras[choice.index].fov
                                                           : 40 * kDegree;

    std::optional<tbb::global_control> threads;
    if (o.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(o.threads));

    // Psurfs and their bottom-level scenes are built once; each frame only
    // moves instances and re-commits the top level.
    std::optional<EmbreeScene> embree;
    try {
        embree.emplace(pose_scene(scene, first_state));
    } catch (const std::exception& e) {
        print_diagnostics(sink, sources);
        std::fprintf(stderr, "peabody render: error: %s\n", e.what());
        return kExitFailure;
    }
    if (automatic) {
        // Independent of which frames this run renders, so that a shot split
        // across processes is seen the same way: the still pose and every
        // frame of the motions' span at this fps.
        embree->update(pose_scene(scene));  // the still pose, whatever frame comes first
        Imath::Box3d bounds = embree->world_bounds();
        if (animation.span()) {
            // At most kBoundsSamples evenly spread frames: a very long shot
            // is not posed frame by frame just to aim the camera.
            constexpr size_t kBoundsSamples = 2000;
            FrameList span = frames_spanning(animation.span()->first, animation.span()->second, o.fps);
            const size_t n = span.frames.size(), samples = std::min(n, kBoundsSamples);
            for (size_t i = 0; i < samples; ++i) {
                const int f = span.frames[samples == 1 ? 0 : i * (n - 1) / (samples - 1)];
                embree->update(pose_scene(scene, animation.state_at(frame_time(f, o.fps))));
                bounds.extendBy(embree->world_bounds());
            }
        }
        RenderCamera framed = frame_bounds(bounds, width, height, choice.fov);
        choice.fixed = framed.camera_to_world;
        choice.name = "auto";
    }
    const bool default_lighting = embree->lights().empty();
    if (default_lighting)
        sink.warning(SourceLoc{0, 0}, "the scene has no light; rendering with a default headlight at the camera, "
                                      "colour (0.8, 0.8, 0.8), ambient (0.5, 0.5, 0.5) (docs/rendering.md)");
    print_diagnostics(sink, sources);

    ImageMetadata meta;
    meta.software = fmt::format("peabody {}", kVersion);
    // Absolute, so that a farm task and a local render of the same file,
    // started from different folders, record the same scene.
    std::error_code ec;
    meta.scene = std::filesystem::weakly_canonical(std::filesystem::absolute(o.scene.scene), ec).string();
    if (ec) meta.scene = o.scene.scene;
    meta.stamped = o.stamp;
    meta.camera = choice.name;
    meta.spp = o.spp;
    meta.fps = o.fps;
    for (const RenderInstance& inst : embree->instances()) {
        meta.segment_names.resize(inst.segment_id);
        meta.segment_names[inst.segment_id - 1] =
            scene.figures[inst.figure].name + "." + scene.figures[inst.figure].segments[inst.segment].name;
    }
    for (const Figure& f : scene.figures) meta.figure_names.push_back(f.name);
    meta.fingerprint = render_fingerprint(o, width, height, aovs, choice, sources, scene);

    RenderSettings settings;
    settings.spp = o.spp;
    settings.falloff = o.falloff == "inverse-square" ? Falloff::InverseSquare : Falloff::None;
    settings.aovs = aovs;

    // A single frame reports in JSON only when asked; a sequence as --progress says.
    const ProgressMode progress = sequence           ? progress_mode_named(o.progress)
                                  : o.progress == "json" ? ProgressMode::Json
                                                         : ProgressMode::None;
    FrameJob job{.scene = scene,
                 .animation = animation,
                 .embree = *embree,
                 .camera = choice,
                 .width = width,
                 .height = height,
                 .fps = o.fps,
                 .default_lighting = default_lighting,
                 .settings = settings,
                 .meta = meta,
                 .image_options = image_options,
                 .outputs = o.outputs,
                 .resume = o.resume,
                 .quiet = o.quiet,
                 .progress = progress,
                 .threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency()};
    return render_frames(job, frames.frames);
}

}  // namespace peabody::cli
