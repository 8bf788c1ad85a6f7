#include "render_command.h"

#include <chrono>
#include <cstdio>
#include <optional>
#include <sstream>

#include <fmt/format.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/expression_text.h"
#include "core/posing.h"
#include "core/suggest.h"
#include "core/units.h"
#include "core/version.h"
#include "render/camera.h"
#include "render/embree_scene.h"
#include "render/image_output.h"
#include "render/output_names.h"
#include "render/renderer.h"

namespace peabody::cli {

namespace {

// Limits that keep a typo from asking for more memory than any machine has;
// the film holds up to ~30 floats per pixel.
constexpr int kMaxDimension = 32768;
constexpr long kMaxPixels = 1L << 28;
constexpr int kMaxSpp = 1 << 16;

struct UsageError {
    std::string message;
};

std::pair<int, int> parse_resolution(const std::string& text) {
    int w = 0, h = 0;
    char x = 0, rest = 0;
    std::istringstream in(text);
    if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> rest))
        throw UsageError{fmt::format("--res: expected WIDTHxHEIGHT such as 1920x1080, not '{}'", text)};
    if (w < 1 || h < 1 || w > kMaxDimension || h > kMaxDimension || static_cast<long>(w) * h > kMaxPixels)
        throw UsageError{fmt::format("--res {}: each side must be 1 to {} pixels and the image at most {} pixels", text,
                                     kMaxDimension, kMaxPixels)};
    return {w, h};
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
        else if (item == "lights" || item == "light") sel.lights = true;
        else
            throw UsageError{fmt::format("--aov: unknown layer '{}' (known: all none Z N albedo ids ambient lights){}", item,
                                         did_you_mean(item, {"all", "none", "Z", "N", "albedo", "ids", "ambient", "lights"}))};
    }
    return sel;
}

std::string cameras_list(const Scene& scene) {
    std::string s;
    for (const Camera& c : scene.cameras) s += (s.empty() ? "" : ", ") + c.name;
    return s.empty() ? "the scene declares none" : "declared: " + s;
}

}  // namespace

CLI::App* add_render_command(CLI::App& app, RenderOptions& o) {
    CLI::App* cmd = app.add_subcommand("render", "Ray-trace the posed environment into images (EXR, PNG, ...)");
    add_scene_options(cmd, o.scene);
    cmd->add_option("-o,--output", o.outputs,
                    "Image to write; the extension picks the format (.exr scene-linear with AOVs, .png display-referred, "
                    "any other OpenImageIO format). #### or %04d is the frame number. Repeatable.")
        ->required()
        ->allow_extra_args(false);
    cmd->add_option("--res", o.resolution, "Resolution WIDTHxHEIGHT")->capture_default_str()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--spp", o.spp, "Samples per pixel")->capture_default_str()->check(CLI::Range(1, kMaxSpp))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("-t,--threads", o.threads, "Threads; 0 = all cores")
        ->capture_default_str()
        ->check(CLI::Range(0, 4096))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("-f,--frame", o.frame, "Frame number: names the output and keys the sample pattern")->capture_default_str()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--camera", o.camera, "Render through this camera of the scene (default: the first declared)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--camera-xform", o.camera_xform,
                    "Camera global transform as a peabody expression, e.g. \"xyz(-20deg,30deg,0deg)*trans(100cm,150cm,400cm)\"")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--fov", o.fov_deg, "Vertical field of view in degrees (default: the camera's, else 40)")
        ->check(CLI::Range(0.001, 179.0))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--falloff", o.falloff, "Light falloff: none (Jack) or inverse-square (colour is the irradiance at 1 m)")
        ->capture_default_str()
        ->check(CLI::IsMember({"none", "inverse-square"}))
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_flag("--float", o.float_exr, "Write EXR channels as 32-bit float instead of half");
    cmd->add_option("--compression", o.compression, "EXR compression: none rle zips zip piz pxr24 b44 b44a dwaa dwab")
        ->capture_default_str()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--aov", o.aovs, "EXR layers besides RGBA, comma-separated: all none Z N albedo ids ambient lights")
        ->capture_default_str()
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--display", o.display, "OpenColorIO display for display-referred formats (default: the config's)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_option("--view", o.view, "OpenColorIO view (default: the display's default)")
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
    cmd->add_flag("-q,--quiet", o.quiet, "Print only errors and warnings");
    cmd->callback([cmd, &o] {
        o.camera_given = cmd->count("--camera") > 0;
        o.camera_xform_given = cmd->count("--camera-xform") > 0;
    });
    return cmd;
}

int run_render(const RenderOptions& o) {
    int width = 0, height = 0;
    AovSelection aovs;
    try {
        std::tie(width, height) = parse_resolution(o.resolution);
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
    ImageOptions image_options;
    image_options.float_exr = o.float_exr;
    image_options.compression = o.compression;
    image_options.display = o.display;
    image_options.view = o.view;
    std::vector<std::string> paths;
    for (const std::string& pattern : o.outputs) {
        paths.push_back(expand_frame_pattern(pattern, o.frame));
        // Found before a long render, not after it.
        std::string problem = check_image_output(paths.back(), image_options);
        if (!problem.empty()) {
            std::fprintf(stderr, "peabody render: error: %s\n", problem.c_str());
            return kExitBadInput;
        }
    }

    SourceManager sources;
    DiagnosticSink sink;
    Scene scene = load_scene(o.scene.scene, load_options(o.scene), sources, sink);
    std::optional<Transform> xform;
    if (!o.camera_xform.empty() && !sink.has_errors())
        xform = evaluate_transform_text("--camera-xform", o.camera_xform, sources, sink);
    if (sink.has_errors()) {
        print_diagnostics(sink, sources);
        return kExitBadInput;
    }
    const Camera* declared = nullptr;
    if (!o.camera.empty()) {
        declared = scene.find_camera(o.camera);
        if (!declared) {
            print_diagnostics(sink, sources);
            std::fprintf(stderr, "peabody render: error: --camera: no camera '%s' in %s (%s)%s\n", o.camera.c_str(),
                         o.scene.scene.c_str(), cameras_list(scene).c_str(), did_you_mean_name(o.camera, scene.cameras).c_str());
            return kExitBadInput;
        }
    } else if (!scene.cameras.empty() && !xform) {
        declared = &scene.cameras.front();
    }

    std::optional<tbb::global_control> threads;
    if (o.threads > 0) threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(o.threads));

    PosedScene posed = pose_scene(scene);
    std::optional<EmbreeScene> embree;
    try {
        embree.emplace(posed);
    } catch (const std::exception& e) {
        print_diagnostics(sink, sources);
        std::fprintf(stderr, "peabody render: error: %s\n", e.what());
        return kExitFailure;
    }

    RenderCamera camera;
    std::string camera_name;
    const double fov = o.fov_deg > 0 ? o.fov_deg * kDegree : declared ? declared->fov : 40 * kDegree;
    if (xform) {
        camera.camera_to_world = *xform;
        camera_name = "command line";
    } else if (declared) {
        for (const PosedCamera& c : posed.cameras)
            if (c.name == declared->name) camera.camera_to_world = c.global;
        camera_name = declared->name;
    } else {
        camera = frame_bounds(embree->world_bounds(), width, height, fov);
        camera_name = "auto";
    }
    camera.width = width;
    camera.height = height;
    camera.fov = fov;

    std::vector<RenderLight> lights = embree->lights();
    if (lights.empty()) {
        sink.warning(SourceLoc{0, 0}, "the scene has no light; rendering with a default headlight at the camera, "
                                      "colour (0.8, 0.8, 0.8), ambient (0.5, 0.5, 0.5) (docs/rendering.md)");
        lights.push_back(default_light(camera));
    }
    print_diagnostics(sink, sources);
    if (std::string problem = check_render_extent(*embree, lights, camera); !problem.empty()) {
        std::fprintf(stderr, "peabody render: error: %s\n", problem.c_str());
        return kExitBadInput;
    }

    RenderSettings settings;
    settings.spp = o.spp;
    settings.frame = static_cast<uint32_t>(o.frame);
    settings.falloff = o.falloff == "inverse-square" ? Falloff::InverseSquare : Falloff::None;
    settings.aovs = aovs;
    RenderStats stats;
    Film film = render_image(*embree, lights, camera, settings, &stats);

    ImageMetadata meta;
    meta.software = fmt::format("peabody {}", kVersion);
    meta.scene = o.scene.scene;
    meta.camera = camera_name;
    meta.frame = o.frame;
    meta.spp = o.spp;
    meta.world_to_camera = camera.world_to_camera_exr();
    meta.world_to_ndc = camera.world_to_ndc();
    meta.render_seconds = stats.seconds;
    for (const RenderInstance& inst : embree->instances()) {
        meta.segment_names.resize(inst.segment_id);
        meta.segment_names[inst.segment_id - 1] =
            posed.figures[inst.figure].name + "." + posed.figures[inst.figure].segments[inst.segment].name;
    }
    for (const PosedFigure& f : posed.figures) meta.figure_names.push_back(f.name);

    if (!o.quiet) {
        const double mrays = (stats.primary_rays + stats.shadow_rays) / std::max(stats.seconds, 1e-9) / 1e6;
        std::printf("rendered %dx%d, %d spp, %zu light%s, camera %s: %.2f s, %.1f Mrays/s on %d threads\n", width, height,
                    o.spp, lights.size(), lights.size() == 1 ? "" : "s", camera_name.c_str(), stats.seconds, mrays,
                    o.threads > 0 ? o.threads : tbb::info::default_concurrency());
    }
    int status = kExitOk;
    for (const std::string& path : paths) {
        std::string error = write_image(path, film, meta, image_options);
        if (!error.empty()) {
            std::fprintf(stderr, "peabody render: error: %s\n", error.c_str());
            status = kExitFailure;
        } else if (!o.quiet) {
            std::printf("wrote %s\n", path.c_str());
        }
    }
    std::fflush(stdout);
    return status;
}

}  // namespace peabody::cli
