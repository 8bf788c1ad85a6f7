#include "golden_command.h"

#include <fmt/format.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <regex>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/error.h"
#include "core/version.h"
#include "frame_files.h"
#include "frame_loop.h"
#include "golden_manifest.h"
#include "golden_report.h"
#include "render/atomic_file.h"
#include "render/contact_sheet.h"
#include "render/embree_device.h"
#include "render/image_compare.h"
#include "render/output_names.h"
#include "render_fingerprint.h"
#include "shot_setup.h"

namespace fs = std::filesystem;

namespace peabody::cli {

namespace {

// The defaults of a new golden's thresholds (docs/golden.md says why).
//   value             one half-float step at 1.0 (2^-10) and a little: what
//                     float rounding of the same shading on another CPU's
//                     Embree kernels can move a value by
//   failing_fraction  0.1%: samples grazing an edge within float rounding
//                     are rare, a real change touches a whole edge or area
//   max_error         one flipped sample of spp changes a pixel by at most
//                     the brightest value / spp (alpha by 1 / spp): value +
//                     max(brightest of the recorded frames, 1) / spp
constexpr double kDefaultValue = 0.001;
constexpr double kDefaultFailingFraction = 0.001;
double default_max_error(double value, double brightest, int spp) { return value + std::max(brightest, 1.0) / spp; }

constexpr const char* kRecord = "peabody golden record";
constexpr const char* kCheck = "peabody golden check";

// A folder of our own for one run's renders, ".WHAT.HOST.PID" in `parent`,
// removed however the run ends but a kill. What a killed run of this host
// left (its process is gone) is removed when the next one starts, so a
// golden folder never keeps stray frames.
class ScratchDir {
public:
    ScratchDir(const fs::path& parent, const char* what)
        : parent_(parent), prefix_(fmt::format(".{}.{}.", what, host_name())),
          path_(parent / fmt::format("{}{}", prefix_, static_cast<long>(getpid()))) {}
    ~ScratchDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;
    const fs::path& path() const { return path_; }
    // Throws an Error when the folder cannot be made.
    void create() const {
        std::error_code ec;
        for (const auto& entry : fs::directory_iterator(parent_, ec)) {
            const std::string name = entry.path().filename().string();
            if (name.rfind(prefix_, 0) != 0) continue;
            const std::string pid = name.substr(prefix_.size());
            if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos || pid.size() > 9) continue;
            if (::kill(static_cast<pid_t>(std::stol(pid)), 0) != 0 && errno == ESRCH) {
                std::error_code ignored;
                fs::remove_all(entry.path(), ignored);
            }
        }
        fs::remove_all(path_, ec);
        fs::create_directories(path_, ec);
        if (ec) throw Error(fmt::format("cannot create the folder '{}': {}", path_.string(), ec.message()));
    }

private:
    fs::path parent_;
    std::string prefix_;
    fs::path path_;
};

// Renders the golden's frames into `into` through the shot of `loaded`, as
// `peabody render` writes frames: the manifest's settings, beauty only (the
// comparison is of R, G, B and A), half or float as recorded, no progress
// (CI has no terminal). Prints every problem, the scene's diagnostics
// first; returns the exit status.
int render_golden_frames(const GoldenOptions& o, const char* command, ShotScene& loaded, const GoldenManifest& m,
                         const fs::path& into) {
    if (loaded.has_errors()) {
        loaded.print_diagnostics();
        return kExitBadInput;
    }
    try {
        const GoldenRenderSettings& r = m.render;
        ShotSettings settings = read_shot_settings(r.resolution, r.spp, r.fps, r.fov_deg.value_or(0), r.falloff,
                                                   r.camera, r.camera_xform, resolve_limits(o.limit_overrides));
        settings.aovs = AovSelection::none();
        ImageOptions image;
        image.float_exr = r.float_exr;
        // -t of this run: the pixels do not depend on it.
        std::optional<tbb::global_control> threads;
        if (o.threads > 0)
            threads.emplace(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(o.threads));
        const std::unique_ptr<ShotRenderer> shot = make_shot(loaded, settings);
        loaded.print_diagnostics();
        const std::vector<std::string> outputs{(into / m.files).string()};
        const FrameJob job{.shot = *shot,
                           .command = command,
                           .fingerprints = render_fingerprints(*shot, image, outputs, loaded.sources(), loaded.scene()),
                           .image_options = image,
                           .outputs = outputs,
                           .quiet = true,
                           .threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency()};
        return render_frames(job, m.frames);
    } catch (const Error& e) {
        loaded.print_diagnostics();
        return report_error(command, e);
    }
}

// How `scene` is read: with the command's -I folders and --limit overrides.
SceneOptions scene_options(const GoldenOptions& o, const std::string& scene) {
    return SceneOptions{scene, o.include_dirs, o.limit_overrides};
}

// Whether the manifest's max_error is the default of its own recorded frames,
// value + max(brightest, 1) / spp, so that a re-record computes it afresh for
// the new settings and frames. Any other value was set by hand (--max-error,
// or an edit of the manifest) and is kept. When a recorded frame cannot be
// read the default cannot be told, and the value is kept: a hand-set cap is
// never lost.
bool max_error_is_default(const GoldenManifest& m, const fs::path& dir) {
    double brightest = 0;
    try {
        for (int f : m.frames)
            brightest = std::max(brightest, brightest_value((dir / expand_frame_pattern(m.files, f)).string()));
    } catch (const Error&) {
        return false;
    }
    // JSON writes the number so that it reads back exactly; the tolerance
    // only absorbs the rounding of the sum. A value typed by hand, even the
    // default's first few digits, is a value set by hand.
    const double computed = default_max_error(m.thresholds.value, brightest, m.render.spp);
    return std::abs(m.thresholds.max_error - computed) <= 1e-12 * computed;
}

// `path` as the manifest writes a scene: relative to the golden folder, so
// that a clone anywhere finds it.
std::string relative_to(const std::string& path, const fs::path& dir) {
    std::error_code ec;
    const fs::path to = fs::weakly_canonical(fs::absolute(path), ec);
    const fs::path from = fs::weakly_canonical(fs::absolute(dir), ec);
    const fs::path rel = to.lexically_relative(from);
    return ec || rel.empty() ? fs::absolute(path).generic_string() : rel.generic_string();
}

fs::path scene_of(const GoldenManifest& m, const fs::path& dir) {
    const fs::path s(m.scene);
    return s.is_absolute() ? s : (dir / s).lexically_normal();
}

std::optional<GoldenManifest> read_manifest(const fs::path& path) {
    SourceManager sources;
    DiagnosticSink sink;
    std::optional<GoldenManifest> m = read_golden_manifest(path.string(), sources, sink);
    print_diagnostics(sink, sources);
    return m;
}

// The frame files of `pattern` (with ####) that are in `dir`, by frame.
std::vector<std::pair<int, fs::path>> frame_files(const fs::path& dir, const std::string& pattern) {
    const size_t hashes = pattern.find('#');
    const size_t count = pattern.find_first_not_of('#', hashes) - hashes;
    auto quote = [](const std::string& s) { return std::regex_replace(s, std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"); };
    const std::regex re(quote(pattern.substr(0, hashes)) + "(-?[0-9]+)" + quote(pattern.substr(hashes + count)));
    std::vector<std::pair<int, fs::path>> out;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
        std::smatch match;
        const std::string name = entry.path().filename().string();
        if (std::regex_match(name, match, re) && expand_frame_pattern(pattern, std::stoi(match[1])) == name)
            out.emplace_back(std::stoi(match[1]), entry.path());
    }
    return out;
}

// A display-referred picture of a scene-linear frame for the report: a
// contact sheet of that one frame at its own size, so it goes through the
// same OpenColorIO view as every PNG peabody writes.
void write_picture(const fs::path& exr, const fs::path& png, int width) {
    ContactSheetOptions options;
    options.columns = 1;
    options.tile_width = std::clamp(width, 1, 8192);
    options.gap = 0;
    options.labels = false;
    write_contact_sheet({ContactSheetFrame{exr.string(), ""}}, options, png.string());
}

// What a previous check left in the report folder, so that it shows only
// this run. Only names a check writes are removed.
void clear_report(const fs::path& report) {
    static const std::regex kOurs(R"(index\.html|.*\.(reference\.png|new\.png|new\.exr|diff\.png|diff\.exr))");
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(report, ec))
        if (entry.is_regular_file() && std::regex_match(entry.path().filename().string(), kOurs))
            fs::remove(entry.path(), ec);
}

int record(const GoldenOptions& o) {
    const fs::path dir(o.dir), manifest_path = dir / kGoldenManifestName;
    std::optional<GoldenManifest> previous;
    std::error_code ec;
    if (fs::exists(manifest_path, ec)) {
        previous = read_manifest(manifest_path);
        if (!previous)
            throw input_error(
                fmt::format("{} cannot be re-recorded until it is mended or removed", manifest_path.string()));
    } else if (o.scene.empty()) {
        throw input_error(fmt::format("{} has no manifest yet: name the scene to record", o.dir));
    }

    // A re-record keeps what the manifest says unless a flag says otherwise.
    GoldenManifest m = previous.value_or(GoldenManifest{});
    m.format = kGoldenFormat;
    m.peabody_version = kVersion;
    const EmbreeBuild here = embree_build();
    m.embree_version = here.version;
    m.embree_isa = here.isa;
    m.files = kGoldenFiles;
    if (!o.scene.empty()) m.scene = relative_to(o.scene, dir);
    const std::string scene = o.scene.empty() ? scene_of(m, dir).string() : o.scene;
    GoldenRenderSettings& s = m.render;
    if (!previous || o.was_given("--res")) s.resolution = o.resolution;
    if (!previous || o.was_given("--spp")) s.spp = o.spp;
    if (!previous || o.was_given("--fps")) s.fps = o.fps;
    if (o.was_given("--camera")) s.camera = o.camera;
    if (o.was_given("--camera-xform")) s.camera_xform = o.camera_xform;
    if (o.was_given("--fov")) s.fov_deg = o.fov_deg;
    if (!previous || o.was_given("--falloff")) s.falloff = o.falloff;
    if (!previous || o.was_given("--float")) s.float_exr = o.float_exr;
    if ((s.camera && s.camera->empty()) || (s.camera_xform && s.camera_xform->empty()))
        throw input_error("--camera and --camera-xform need a value");

    const Limits limits = resolve_limits(o.limit_overrides);
    if (o.was_given("--frames")) {
        m.frames = frames_option(o.frames, limits.frames);
    } else if (o.was_given("--frame")) {
        m.frames = {o.frame};
    }
    ShotScene loaded(scene_options(o, scene), s.camera_xform.value_or(""));
    if (!previous && !o.was_given("--frames") && !o.was_given("--frame")) {
        // As `peabody render` chooses: every frame the motions span, else frame 1.
        if (loaded.has_errors()) {
            loaded.print_diagnostics();
            return kExitBadInput;
        }
        m.frames = loaded.default_frames(s.fps, limits.frames);
    }

    // Decided before the new frames replace the ones it was computed from.
    const bool recompute_max_error = !previous || max_error_is_default(*previous, dir);

    // Rendered beside the folder's frames, then moved in: a failed render
    // leaves the golden as it was.
    fs::create_directories(dir, ec);
    if (ec) throw input_error(fmt::format("cannot create the folder '{}': {}", o.dir, ec.message()));
    ScratchDir scratch(dir, "record");
    scratch.create();
    if (int status = render_golden_frames(o, kRecord, loaded, m, scratch.path()); status != kExitOk) return status;

    double brightest = 0;
    for (int f : m.frames)
        brightest = std::max(brightest, brightest_value((scratch.path() / expand_frame_pattern(m.files, f)).string()));
    CompareThresholds& t = m.thresholds;
    if (!previous || o.was_given("--value")) t.value = o.was_given("--value") ? o.value : kDefaultValue;
    if (!previous || o.was_given("--failing-fraction"))
        t.failing_fraction = o.was_given("--failing-fraction") ? o.failing_fraction : kDefaultFailingFraction;
    // A default max error follows the settings and frames it was computed
    // from; one set by hand stays what it was set to.
    const bool kept_by_hand = !o.was_given("--max-error") && !recompute_max_error;
    if (o.was_given("--max-error")) t.max_error = o.max_error;
    else if (recompute_max_error)
        t.max_error = default_max_error(t.value, brightest, s.spp);

    // The frames first, then frames no longer recorded go, then the manifest:
    // until it is written the old manifest names frames that all still exist.
    for (int f : m.frames) {
        const std::string name = expand_frame_pattern(m.files, f);
        fs::rename(scratch.path() / name, dir / name, ec);
        if (ec) throw Error(fmt::format("cannot write '{}': {}", (dir / name).string(), ec.message()));
    }
    for (const auto& [frame, path] : frame_files(dir, m.files))
        if (std::find(m.frames.begin(), m.frames.end(), frame) == m.frames.end()) fs::remove(path, ec);
    write_output_file(manifest_path.string(), golden_manifest_text(m));
    if (!o.quiet)
        std::printf(
            "recorded %zu frame%s (%s) of %s at %s, %d spp into %s\nthresholds: value %g, failing fraction %g, max "
            "error %g%s\n",
            m.frames.size(), m.frames.size() == 1 ? "" : "s", compact_frame_list(m.frames).c_str(), scene.c_str(),
            s.resolution.c_str(), s.spp, manifest_path.string().c_str(), t.value, t.failing_fraction, t.max_error,
            kept_by_hand ? " (set by hand: kept)" : "");
    return kExitOk;
}

int check(const GoldenOptions& o) {
    const fs::path dir(o.dir), manifest_path = dir / kGoldenManifestName;
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw input_error(fmt::format("no golden folder '{}' (peabody golden record makes one)", o.dir));
    const std::optional<GoldenManifest> manifest = read_manifest(manifest_path);
    if (!manifest) return kExitBadInput;
    const GoldenManifest& m = *manifest;
    const EmbreeBuild here = embree_build();
    GoldenRun run{o.dir, o.scene.empty() ? scene_of(m, dir).string() : o.scene, m,
                  golden_rule(m, kVersion, here.version, here.isa)};
    if (!o.scene.empty() && relative_to(o.scene, dir) != m.scene && !o.quiet)
        std::printf("note: checking %s against frames recorded from %s\n", o.scene.c_str(), scene_of(m, dir).string().c_str());

    const fs::path report = o.report.empty() ? fs::path("golden-report") / fs::absolute(dir).lexically_normal().filename()
                                             : fs::path(o.report);
    fs::create_directories(report, ec);
    if (ec) throw input_error(fmt::format("cannot create the report folder '{}': {}", report.string(), ec.message()));
    clear_report(report);
    ScratchDir scratch(report, "render");
    scratch.create();
    ShotScene loaded(scene_options(o, run.scene), m.render.camera_xform.value_or(""));
    if (int status = render_golden_frames(o, kCheck, loaded, m, scratch.path()); status != kExitOk) {
        report_error(kCheck, Error(fmt::format("the render of {} failed, so nothing was compared", run.scene)));
        return status;
    }

    std::vector<FrameVerdict> verdicts;
    int width = 0;
    std::sscanf(m.render.resolution.c_str(), "%d", &width);
    bool written = true;
    for (int f : m.frames) {
        FrameVerdict v;
        v.frame = f;
        const std::string name = expand_frame_pattern(m.files, f);
        const fs::path reference = dir / name, rendered = scratch.path() / name;
        // A frame that cannot be compared is a verdict of its own, shown in
        // the table; the other frames are compared still.
        if (!fs::exists(reference, ec)) {
            v.problem = fmt::format("no reference {}", reference.string());
        } else {
            try {
                v.comparison = compare_images(reference.string(), rendered.string(), run.rule.thresholds);
            } catch (const Error& e) {
                v.problem = e.what();
            }
        }
        if (!v.pass()) {
            // What a person needs to judge the change, named after the frame.
            const std::string stem = fs::path(name).stem().string();
            try {
                v.new_exr = stem + ".new.exr";
                fs::rename(rendered, report / v.new_exr, ec);
                if (ec) throw Error(ec.message());
                v.new_png = stem + ".new.png";
                write_picture(report / v.new_exr, report / v.new_png, width);
                if (fs::exists(reference, ec)) {
                    v.reference_png = stem + ".reference.png";
                    write_picture(reference, report / v.reference_png, width);
                }
                if (v.problem.empty()) {
                    v.diff_exr = stem + ".diff.exr";
                    v.diff_png = stem + ".diff.png";
                    write_difference_images(reference.string(), (report / v.new_exr).string(), run.rule.thresholds,
                                            (report / v.diff_exr).string(), (report / v.diff_png).string());
                }
            } catch (const Error& e) {
                report_error(kCheck, e.within(fmt::format("frame {}: ", f)));
                written = false;
            }
        }
        verdicts.push_back(std::move(v));
    }
    const std::string table = golden_table(run, verdicts);
    std::fwrite(table.data(), 1, table.size(), stdout);
    const fs::path html = report / "index.html";
    try {
        write_output_file(html.string(), golden_html(run, verdicts));
        std::printf("report: %s\n", html.string().c_str());
    } catch (const Error& e) {
        report_error(kCheck, e);
        written = false;
    }
    std::fflush(stdout);
    const bool all_pass = std::all_of(verdicts.begin(), verdicts.end(), [](const FrameVerdict& v) { return v.pass(); });
    return all_pass && written ? kExitOk : kExitFailure;
}

}  // namespace

int run_golden_record(const GoldenOptions& o) {
    return run_reporting(kRecord, [&] { return record(o); });
}

int run_golden_check(const GoldenOptions& o) {
    return run_reporting(kCheck, [&] { return check(o); });
}

}  // namespace peabody::cli
