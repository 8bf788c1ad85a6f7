// A shot as a user renders it: `peabody render` of a 48-frame shot of a
// 20-segment figure of about a million triangles (bench/shot_scene.h), 2
// lights, 640x480, 4 spp, PNG out, one process for every frame, against the
// least an Embree renderer has to do for the same frames
// (bench/minimal_embree.h), the `minimal_embree` executable, run in the
// same bench run. Both are timed wall-clock from spawn to exit, each
// `--runs` times (3 by default), alternating which goes first; the medians
// are compared.
//
//   scripts/bench shot [--triangles N] [--runs N] [--keep]
//
// --triangles: the scene's size (default 1000000; the issue also measured
// 100000). --keep: leave the temporary folder (scene and frames) and print
// its path.
//
// Before timing, `peabody check` must accept the generated scene. After
// timing, the outputs must be the same work: 48 PNGs of 640x480 from
// peabody, 48 PPMs from the minimal renderer, and per frame the minimal
// renderer's coverage and brightness close to peabody's (its alpha, its
// pixels), both read with OpenImageIO. Any failure exits 1 with no summary
// line.
//
// The last line printed is the summary scripts/bench promises:
//   shot: vs_minimal_embree=R fps=F peak_rss_mb=P
// R = peabody's median time / the minimal renderer's, F = 48 / peabody's
// median time, P = peabody's median peak RSS in MB (GNU time's %M). Target:
// R <= 1.
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "shot_scene.h"

extern char** environ;

namespace {

using namespace peabody::bench;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

constexpr int kWidth = kShotWidth, kHeight = kShotHeight, kSpp = kShotSpp;
constexpr int kFrames = kShotLastFrame - kShotFirstFrame + 1;
static_assert(kFrames == 48);

// How close the minimal renderer's frames must be to peabody's to count as
// the same work. Coverage: the filters differ (peabody's Gaussian reaches
// 1.5 px, the box 0.5 px), which moves edge pixels only; 0.0001 of the image
// apart at most when first measured. Brightness (mean linear luminance over
// black): the samples, the filter and the 8-bit rounding differ, the
// lighting must not; 0.1 % apart at most when first measured.
constexpr double kCoverageTolerance = 0.005;   // absolute, per frame
constexpr double kBrightnessTolerance = 0.05;  // relative, per frame

struct Options {
    size_t triangles = 1000000;
    int runs = 3;
    bool keep = false;
};

// Stops the bench: main prints the message and exits 1, after the temporary
// folder is removed (unless --keep).
[[noreturn]] void fail(const std::string& message) { throw std::runtime_error(message); }

Options parse_options(int argc, char** argv) {
    Options o;
    auto number = [&](int& i, const char* flag) {
        if (i + 1 >= argc) fail(fmt::format("{} needs a value", flag));
        char* end = nullptr;
        const long long v = std::strtoll(argv[++i], &end, 10);
        if (*end != '\0' || v < 1) fail(fmt::format("{}: expected a whole number from 1, not '{}'", flag, argv[i]));
        return v;
    };
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--triangles")
            o.triangles = static_cast<size_t>(number(i, "--triangles"));
        else if (arg == "--runs")
            o.runs = static_cast<int>(std::min(number(i, "--runs"), 100LL));
        else if (arg == "--keep")
            o.keep = true;
        else
            fail("unknown argument '" + arg + "' (usage: scripts/bench shot [--triangles N] [--runs N] [--keep])");
    }
    return o;
}

// The scene and every frame, in a temporary folder removed at the end
// unless --keep.
class TempFolder {
public:
    explicit TempFolder(bool keep) : keep_(keep) {
        std::string pattern = (fs::temp_directory_path() / "peabody-shot-XXXXXX").string();
        if (!mkdtemp(pattern.data())) fail("cannot create a temporary folder");
        path_ = pattern;
    }
    ~TempFolder() {
        std::error_code ec;
        if (!keep_) fs::remove_all(path_, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
    bool keep_;
};

// ------------------------------------------------------------ processes

struct Process {
    int exit_status = -1;    // -1: GNU time was killed by a signal
    double seconds = 0;      // wall clock, spawn to exit
    double cpu_seconds = 0;  // user + system, all its threads: what another process's load does not change much
    double peak_rss_mb = 0;
};

std::string read_text(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

std::string last_line(const std::string& text) {
    std::string t = text;
    while (!t.empty() && t.back() == '\n') t.pop_back();
    const size_t nl = t.rfind('\n');
    return nl == std::string::npos ? t : t.substr(nl + 1);
}

// Runs `args` to completion with stdout and stderr into files. The wall time
// is the whole process's, spawn to exit; the CPU time comes with it from
// wait4. The peak RSS does not: a child's ru_maxrss on Linux is at least its
// parent's RSS when it was spawned (exec records the high-water mark of the
// memory it leaves, which for a spawned child is the parent's), and this
// process, with OpenImageIO's libraries loaded, is about 130 MB. So `args`
// runs under GNU time (about 1 MB), whose own child's peak is its own, and
// GNU time writes it to a file beside `out`. Its start (about 1 ms) is in
// the wall and CPU times, the same on both sides.
Process run_process(const std::vector<std::string>& args, const fs::path& out, const fs::path& err) {
    const std::string time_exe = PEABODY_GNU_TIME;
    if (time_exe.ends_with("-NOTFOUND"))
        fail("the shot bench needs GNU time (Debian package time, in scripts/install-deps) to measure peak RSS");
    const fs::path rss_file = fs::path(out).replace_extension(".peak_rss");
    std::vector<std::string> timed = {time_exe, "-f", "%M", "-o", rss_file.string()};
    timed.insert(timed.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (const std::string& a : timed) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    pid_t pid = 0;
    const auto start = Clock::now();
    const int error = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (error != 0) fail(fmt::format("cannot start {}: {}", time_exe, std::strerror(error)));
    int status = 0;
    rusage usage{};
    if (wait4(pid, &status, 0, &usage) != pid) fail("wait4 failed for " + args[0]);
    Process p;
    p.seconds = std::chrono::duration<double>(Clock::now() - start).count();
    // GNU time exits with its child's status (128 + the signal's number
    // after a signal).
    p.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    auto seconds = [](const timeval& t) { return t.tv_sec + t.tv_usec / 1e6; };
    // GNU time's own, and its child's, which it waited for.
    p.cpu_seconds = seconds(usage.ru_utime) + seconds(usage.ru_stime);
    // Kilobytes, on the file's last line: a line saying the command failed
    // may come first.
    const std::string kilobytes = last_line(read_text(rss_file));
    char* end = nullptr;
    const double kb = std::strtod(kilobytes.c_str(), &end);
    if (p.exit_status == 0 && (kilobytes.empty() || *end != '\0'))
        fail(fmt::format("GNU time gave no peak RSS for {} in {}", args[0], rss_file.string()));
    p.peak_rss_mb = kb / 1024.0;
    return p;
}

// A process that failed stops the bench, with what it printed.
void require_success(const Process& p, const std::string& what, const fs::path& out, const fs::path& err) {
    if (p.exit_status == 0) return;
    std::fprintf(stderr, "%s%s", read_text(out).c_str(), read_text(err).c_str());
    fail(fmt::format("{} failed (exit status {})", what, p.exit_status));
}

// ------------------------------------------------------------ the two renderers

struct Shot {
    fs::path folder, env, peabody_out, minimal_out;
    std::vector<std::string> peabody_command;
};

std::string frame_path(const fs::path& folder, int frame, const char* extension) {
    return (folder / fmt::format("frame.{:04d}.{}", frame, extension)).string();
}

// The frames' folder emptied, so that every run writes every frame and the
// check after it counts only what that run wrote.
void fresh_folder(const fs::path& folder) {
    fs::remove_all(folder);
    fs::create_directories(folder);
}

// Every frame was written, and nothing else.
void require_frames(const fs::path& folder, const char* extension, const std::string& who) {
    size_t files = 0;
    for (const auto& entry : fs::directory_iterator(folder))
        files += entry.path().extension() == std::string(".") + extension;
    for (int f = kShotFirstFrame; f <= kShotLastFrame; ++f)
        if (!fs::is_regular_file(frame_path(folder, f, extension)))
            fail(fmt::format("{} did not write {}", who, frame_path(folder, f, extension)));
    if (files != kFrames) fail(fmt::format("{} wrote {} .{} files, not {}", who, files, extension, kFrames));
}

Process run_peabody(const Shot& shot) {
    fresh_folder(shot.peabody_out);
    const fs::path out = shot.folder / "peabody.stdout", err = shot.folder / "peabody.stderr";
    const Process p = run_process(shot.peabody_command, out, err);
    require_success(p, "peabody render", out, err);
    require_frames(shot.peabody_out, "png", "peabody render");
    return p;
}

Process run_minimal(const Shot& shot) {
    fresh_folder(shot.minimal_out);
    const fs::path out = shot.folder / "minimal.stdout", err = shot.folder / "minimal.stderr";
    const std::vector<std::string> args = {MINIMAL_EMBREE_EXE, shot.env.string(), shot.minimal_out.string()};
    const Process p = run_process(args, out, err);
    require_success(p, "the minimal renderer", out, err);
    require_frames(shot.minimal_out, "ppm", "the minimal renderer");
    return p;
}

// ------------------------------------------------------------ same work

double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }
double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

struct FrameLook {
    double coverage = 0;    // mean alpha (peabody) or share of primary rays that hit (minimal)
    double brightness = 0;  // mean linear luminance over black
};

// An 8-bit image of the shot's size, read with OpenImageIO: row by row from
// the top, `channels` bytes a pixel, the values as stored. `format` is
// OpenImageIO's name for the file format it must be; `config` the hints to
// read it with.
std::vector<uint8_t> read_frame(const std::string& path, const char* format, int channels,
                                const OIIO::ImageSpec& config) {
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) fail("cannot read " + path + ": " + OIIO::geterror());
    const OIIO::ImageSpec& spec = in->spec();
    if (std::string(in->format_name()) != format || spec.width != kWidth || spec.height != kHeight ||
        spec.nchannels != channels)
        fail(fmt::format("{} is a {}x{} {} image with {} channels, not a {}x{} {} one with {}", path, spec.width,
                         spec.height, in->format_name(), spec.nchannels, kWidth, kHeight, format, channels));
    std::vector<uint8_t> pixels(static_cast<size_t>(kWidth) * kHeight * channels);
    if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::UINT8, pixels.data()))
        fail("cannot decode " + path + ": " + in->geterror());
    return pixels;
}

// One of peabody's PNGs: it must be 640x480 with alpha. PNG stores colours
// un-premultiplied in sRGB, and they are read as stored: by default
// OpenImageIO would premultiply them by alpha, and the brightness below
// would count alpha twice at the figure's edges.
FrameLook look_at_png(const std::string& path) {
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    const std::vector<uint8_t> pixels = read_frame(path, "png", 4, config);
    FrameLook look;
    for (size_t p = 0; p < pixels.size(); p += 4) {
        const double a = pixels[p + 3] / 255.0;
        look.coverage += a;
        look.brightness += a * luminance(srgb_to_linear(pixels[p] / 255.0), srgb_to_linear(pixels[p + 1] / 255.0),
                                         srgb_to_linear(pixels[p + 2] / 255.0));
    }
    look.coverage /= kWidth * kHeight;
    look.brightness /= kWidth * kHeight;
    return look;
}

// One of the minimal renderer's PPMs: sRGB over black.
double brightness_of_ppm(const std::string& path) {
    const std::vector<uint8_t> rgb = read_frame(path, "pnm", 3, OIIO::ImageSpec());
    double sum = 0;
    for (size_t p = 0; p < rgb.size(); p += 3)
        sum += luminance(srgb_to_linear(rgb[p] / 255.0), srgb_to_linear(rgb[p + 1] / 255.0),
                         srgb_to_linear(rgb[p + 2] / 255.0));
    return sum / (kWidth * kHeight);
}

// The minimal renderer's own report (its stdout): the totals line, and the
// coverage of each frame.
struct MinimalReport {
    std::string totals;
    std::vector<double> coverage;  // by frame - kShotFirstFrame
};

MinimalReport read_minimal_report(const fs::path& path) {
    MinimalReport r;
    r.coverage.assign(kFrames, -1);
    std::istringstream in(read_text(path));
    for (std::string line; std::getline(in, line);) {
        int frame = 0;
        double c = 0;
        if (line.starts_with("minimal: "))
            r.totals = line.substr(9);
        else if (std::sscanf(line.c_str(), "coverage %d %lf", &frame, &c) == 2 && frame >= kShotFirstFrame &&
                 frame <= kShotLastFrame)
            r.coverage[frame - kShotFirstFrame] = c;
    }
    if (r.totals.empty() || std::count(r.coverage.begin(), r.coverage.end(), -1.0) > 0)
        fail("the minimal renderer's report is incomplete: " + path.string());
    return r;
}

// Both renderers drew the same thing: every frame covers about as much of the
// image, about as brightly. Prints the worst differences.
void require_same_work(const Shot& shot, const MinimalReport& report) {
    double worst_coverage = 0, worst_brightness = 0, coverage_sum = 0;
    for (int f = kShotFirstFrame; f <= kShotLastFrame; ++f) {
        const FrameLook p = look_at_png(frame_path(shot.peabody_out, f, "png"));
        const double coverage = report.coverage[f - kShotFirstFrame];
        const double brightness = brightness_of_ppm(frame_path(shot.minimal_out, f, "ppm"));
        if (coverage < 0.01)
            fail(fmt::format("the minimal renderer's frame {} is empty (coverage {:.4f})", f, coverage));
        const double dc = std::abs(coverage - p.coverage);
        const double db = std::abs(brightness - p.brightness) / std::max(p.brightness, 1e-9);
        worst_coverage = std::max(worst_coverage, dc);
        worst_brightness = std::max(worst_brightness, db);
        coverage_sum += p.coverage;
        if (dc > kCoverageTolerance || db > kBrightnessTolerance)
            fail(
                fmt::format("frame {}: peabody covers {:.4f} of the image at brightness {:.5f}, the minimal renderer "
                            "{:.4f} at {:.5f}: not the same work",
                            f, p.coverage, p.brightness, coverage, brightness));
    }
    std::printf(
        "same work: %d PNGs of %dx%d RGBA and %d PPMs; peabody covers %.1f%% of the image on average; "
        "per frame at most %.4f coverage and %.1f%% brightness apart\n",
        kFrames, kWidth, kHeight, kFrames, 100 * coverage_sum / kFrames, worst_coverage, 100 * worst_brightness);
}

// ------------------------------------------------------------ reporting

std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.starts_with("model name")) return line.substr(line.find(':') + 2);
    return "unknown";
}

std::string load_average() {
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) != 3) return "unknown";
    return fmt::format("{:.2f} {:.2f} {:.2f}", load[0], load[1], load[2]);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::string joined(const std::vector<std::string>& words) {
    std::string s;
    for (const std::string& w : words) s += (s.empty() ? "" : " ") + w;
    return s;
}

// The whole bench; throws on any failure.
void run_bench(const Options& options) {
    std::printf("machine: %s, %d threads, load average at the start %s\n", cpu_model().c_str(),
                tbb::info::default_concurrency(), load_average().c_str());

    TempFolder folder(options.keep);
    Shot shot;
    shot.folder = folder.path();
    const ShotScene scene = write_shot_scene(folder.path(), options.triangles);
    shot.env = scene.env;
    shot.peabody_out = folder.path() / "peabody";
    shot.minimal_out = folder.path() / "minimal";
    shot.peabody_command = {PEABODY_EXE,
                            "render",
                            shot.env.string(),
                            "-o",
                            (shot.peabody_out / "frame.####.png").string(),
                            "--frames",
                            fmt::format("{}-{}", kShotFirstFrame, kShotLastFrame),
                            "--spp",
                            std::to_string(kSpp),
                            "--res",
                            fmt::format("{}x{}", kWidth, kHeight)};
    std::printf("scene: %s: %d segments, %d joints, %d lights, %d motions, %zu triangles in %.1f MB of psurf text\n",
                scene.env.c_str(), scene.segments, scene.joints, scene.lights, scene.motions, scene.triangles,
                scene.psurf_bytes / 1e6);

    // The scene must be what peabody accepts before it is worth timing.
    {
        const fs::path out = folder.path() / "check.stdout", err = folder.path() / "check.stderr";
        const Process check = run_process({PEABODY_EXE, "check", shot.env.string()}, out, err);
        require_success(check, "peabody check", out, err);
        std::printf("peabody check: %s\n", last_line(read_text(out) + read_text(err)).c_str());
    }

    std::printf("peabody: %s\n", joined(shot.peabody_command).c_str());
    std::printf("minimal: %s %s %s\n", MINIMAL_EMBREE_EXE, shot.env.c_str(), shot.minimal_out.c_str());
    std::vector<double> peabody_s, minimal_s, peabody_cpu, minimal_cpu, peabody_rss, minimal_rss;
    for (int run = 0; run < options.runs; ++run) {
        // Alternating which goes first spreads the machine's drift over both.
        Process p, m;
        if (run % 2 == 0) {
            p = run_peabody(shot);
            m = run_minimal(shot);
        } else {
            m = run_minimal(shot);
            p = run_peabody(shot);
        }
        std::printf(
            "run %d: peabody %.3f s (CPU %.2f s, peak RSS %.0f MB), minimal %.3f s (CPU %.2f s, peak RSS %.0f "
            "MB), ratio %.3f (CPU %.3f), load %s\n",
            run + 1, p.seconds, p.cpu_seconds, p.peak_rss_mb, m.seconds, m.cpu_seconds, m.peak_rss_mb,
            p.seconds / m.seconds, p.cpu_seconds / m.cpu_seconds, load_average().c_str());
        std::fflush(stdout);
        peabody_s.push_back(p.seconds);
        minimal_s.push_back(m.seconds);
        peabody_cpu.push_back(p.cpu_seconds);
        minimal_cpu.push_back(m.cpu_seconds);
        peabody_rss.push_back(p.peak_rss_mb);
        minimal_rss.push_back(m.peak_rss_mb);
    }

    // The last run's frames, which both folders hold.
    const MinimalReport report = read_minimal_report(folder.path() / "minimal.stdout");
    std::printf("peabody said: %s\n", last_line(read_text(folder.path() / "peabody.stdout")).c_str());
    std::printf("minimal said: %s\n", report.totals.c_str());
    require_same_work(shot, report);

    const double p = median(peabody_s), m = median(minimal_s);
    std::printf(
        "%d frames, %dx%d, %d spp, %zu triangles; medians of %d run%s: peabody %.3f s (%.2f fps, peak RSS %.0f "
        "MB), minimal Embree %.3f s (%.2f fps, peak RSS %.0f MB)\n",
        kFrames, kWidth, kHeight, kSpp, scene.triangles, options.runs, options.runs == 1 ? "" : "s", p, kFrames / p,
        median(peabody_rss), m, kFrames / m, median(minimal_rss));
    // On a loaded machine wall time also counts waiting for a core; CPU time
    // mostly does not, so this ratio says whether the wall ratio is the work's.
    std::printf("CPU time, medians: peabody %.2f s, minimal Embree %.2f s, ratio %.3f\n", median(peabody_cpu),
                median(minimal_cpu), median(peabody_cpu) / median(minimal_cpu));
    std::printf("machine: %s, load average at the end %s\n", cpu_model().c_str(), load_average().c_str());
    if (options.keep) std::printf("kept: %s\n", folder.path().c_str());
    std::printf("shot: vs_minimal_embree=%.3f fps=%.2f peak_rss_mb=%.0f\n", p / m, kFrames / p, median(peabody_rss));
}

}  // namespace

int main(int argc, char** argv) {
    try {
        run_bench(parse_options(argc, argv));
        return 0;
    } catch (const std::exception& e) {
        std::fflush(stdout);
        std::fprintf(stderr, "shot bench: %s\n", e.what());
        return 1;
    }
}
