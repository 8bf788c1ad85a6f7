// Rendering a sequence: frames per second, and the share of each frame spent
// posing (motion evaluation, forward kinematics, moving the Embree instances
// and re-committing the top level) rather than rendering. Target: posing
// under 1 % of the frame.
//
// Two shots, each rendered frame by frame through ShotRenderer exactly as
// `peabody render` renders them (render/shot_renderer.h): its default frames
// (every frame the motions span, frame f at time f / kFps), its camera (the
// scene's first, else the automatic view of the whole shot), its lights.
//
//     ShotRenderer::pose(f)     Animation::state_at, pose_scene, EmbreeScene::update   pose
//     ShotRenderer::render(f)   pose(f), then camera, lights, render_image, metadata   render
//
// - figure100: generated here as peabody text (load_scene_text), its psurfs
//   written to a temporary folder: a figure of 100 segments (a spine of 20
//   with two legs of two segments each) joined by 99 typed joints of 1 to 3
//   degrees of freedom (rotations, and a translation on every fourth spine
//   joint), driven by joint motions on every joint under all four velocity
//   controls, some moving one joint and some twenty, and a figure motion;
//   a floor; a lamp whose light changes colour (a light motion) while its
//   figure moves it (a figure motion), with a bulb psurf of its own so that
//   its shadow scene is re-committed too.
// - demo: the shot in kDemoShot, loaded from disk.
//
// Each repetition renders every frame of the shot once, in order; every
// figure is the median of the repetitions. The per-frame pose and render
// times are measured inside the same frames (so posing runs with the caches
// a render leaves behind); a pose-only pass over the same frames, with warm
// caches, is reported beside it.
//
// The last line printed is the summary scripts/bench promises:
//   sequence: pose_share=P fps=F
// for figure100: P = pose / (pose + render), F = frames per second (whole
// frames, wall clock).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/diagnostics.h"
#include "core/loader.h"
#include "core/units.h"
#include "motion/animation.h"
#include "motion/frame_list.h"
#include "render/shot_renderer.h"
#include "summary_reporter.h"

namespace {

using namespace peabody;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

// The demo shot. For now the reference's motion example (a chain of four
// links, a motion group and one motion; no light, no camera).
const std::string kDemoShot = PEABODY_SCENES "/shot/shot.env";

constexpr int kWidth = 640, kHeight = 360, kSpp = 4;
constexpr double kFps = 24;
constexpr int kRepetitions = 5;  // unless --benchmark_repetitions=N is given
constexpr int kPoseOnlyPasses = 20;  // passes over the shot per pose-only repetition

// figure100's shape, and the length of its figure motions (the staggered
// joint motions end a little later: the shot is 0 to 2.37 s, frames 0-57).
constexpr int kSpine = 20;                      // spine segments, each with two legs of two segments
constexpr int kSegments = kSpine + 4 * kSpine;  // 100
constexpr double kShotSeconds = 2;
static_assert(kSegments == 100);

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// ------------------------------------------------------------ figure100

// A temporary folder for the generated psurfs, removed at the end.
class TempFolder {
public:
    TempFolder() {
        std::string pattern = (fs::temp_directory_path() / "peabody-sequence-XXXXXX").string();
        if (!mkdtemp(pattern.data())) {
            std::perror("sequence bench: mkdtemp");
            std::exit(1);
        }
        path_ = pattern;
    }
    ~TempFolder() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    const fs::path& path() const { return path_; }

private:
    fs::path path_;
};

// A box [lo, hi] as psurf text, n x n quads a side, nodes shared along the
// edges (a closed surface), every face counter-clockwise seen from outside.
std::string box_psurf(const Imath::V3d& lo, const Imath::V3d& hi, int n) {
    std::vector<Imath::V3d> nodes;
    std::vector<int> lattice(static_cast<size_t>(n + 1) * (n + 1) * (n + 1), 0);
    auto node = [&](const int c[3]) {
        int& id = lattice[(static_cast<size_t>(c[0]) * (n + 1) + c[1]) * (n + 1) + c[2]];
        if (id == 0) {
            nodes.emplace_back(lo.x + (hi.x - lo.x) * c[0] / n, lo.y + (hi.y - lo.y) * c[1] / n,
                               lo.z + (hi.z - lo.z) * c[2] / n);
            id = static_cast<int>(nodes.size());  // psurf nodes count from 1
        }
        return id;
    };
    std::string faces;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            // Cells span the two following axes b, c with e_b x e_c = e_axis:
            // in that order on the + side, reversed on the - side.
            const int b = (axis + 1) % 3, c = (axis + 2) % 3;
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k) {
                    auto at = [&](int jb, int kc) {
                        int l[3];
                        l[axis] = side ? n : 0;
                        l[b] = jb;
                        l[c] = kc;
                        return node(l);
                    };
                    if (side)
                        faces += fmt::format("{} {} {} {};\n", at(j, k), at(j + 1, k), at(j + 1, k + 1), at(j, k + 1));
                    else
                        faces += fmt::format("{} {} {} {};\n", at(j, k), at(j, k + 1), at(j + 1, k + 1), at(j + 1, k));
                }
        }
    std::string text = "{ generated by bench/sequence_bench.cpp }\n";
    for (const Imath::V3d& p : nodes) text += fmt::format("{:.3f} {:.3f} {:.3f}\n", p.x, p.y, p.z);
    return text + ";;\n" + faces + ";;\n";
}

void write_file(const fs::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) {
        std::fprintf(stderr, "sequence bench: cannot write %s\n", path.c_str());
        std::exit(1);
    }
}

// The psurfs figure100 names, each a few hundred triangles.
void write_psurfs(const fs::path& folder) {
    write_file(folder / "head.pss", box_psurf({-14, -5, -6}, {3, 5, 6}, 6));
    write_file(folder / "body.pss", box_psurf({-14, -4, -5}, {0, 4, 5}, 6));
    write_file(folder / "thigh.pss", box_psurf({-1.5, -1.5, 0}, {1.5, 1.5, 12}, 4));
    write_file(folder / "shin.pss", box_psurf({-1.2, -1.2, 0}, {1.2, 1.2, 14}, 4));
    write_file(folder / "bulb.pss", box_psurf({-4, -4, -4}, {4, 4, 4}, 2));
    write_file(folder / "floor.pss", box_psurf({-360, -4, -110}, {110, 0, 110}, 8));
}

const char* const kControls[] = {"constant", "accelerate", "decelerate", "ease in/ease out"};

std::string motion_text(const std::string& name, const std::string& figure, const char* type, double start,
                        double duration, const char* control, const std::string& data) {
    return fmt::format(
        "motion {} {{\n    figure = (figure){};\n    type = \"{}\";\n    starttime = {:.3f}sec;\n"
        "    duration = {:.3f}sec;\n    velocitycontrol = \"{}\";\n    data = {};\n}}\n",
        name, figure, type, start, duration, control, data);
}

std::string joint_goal(const std::string& joint, const std::string& values) {
    return fmt::format("jointref((figure)crawler, \"{}\"), ({})", joint, values);
}

// Every fourth spine joint also telescopes: a translation along the spine.
bool telescopes(int i) { return i % 4 == 0; }

// The environment: the figure crawler (100 segments, 99 joints), a floor, a
// lamp, and their motions.
std::string figure100_text() {
    std::string t = "// figure100: generated by bench/sequence_bench.cpp\n";
    t += R"(
attribute shell { diffuse = (0.55,0.35,0.2); specular = (0.3,0.3,0.3); glossiness = 25; }
attribute limb { diffuse = (0.3,0.45,0.25); }
attribute stone { diffuse = (0.6,0.6,0.58); }
figure floor {
    segment slab { psurf = "floor.pss"; attribute = stone; site base->location = trans(0cm,0cm,0cm); }
    root = slab.base;
    location = trans(0cm,0cm,0cm);
}
figure lamp {
    light bulb {
        psurf = "bulb.pss";
        color = (1,0.95,0.9);
        ambient = (0.15,0.15,0.15);
        site base->location = trans(0cm,0cm,0cm);
    }
    root = bulb.base;
    location = trans(-100cm,120cm,60cm);
}
figure crawler {
)";
    for (int i = 0; i < kSpine; ++i) {
        t += fmt::format(
            "    segment body{0} {{\n        psurf = \"{1}\";\n        attribute = shell;\n"
            "        site front->location = trans(0cm,0cm,0cm);\n"
            "        site back->location = trans(-16cm,0cm,0cm);\n"
            "        site left->location = trans(-7cm,0cm,5cm);\n"
            "        site right->location = xyz(0deg,180deg,0deg) * trans(-7cm,0cm,-5cm);\n    }}\n",
            i, i == 0 ? "head.pss" : "body.pss");
        for (const char* side : {"l", "r"})
            t += fmt::format(
                "    segment thigh{0}{1} {{ psurf = \"thigh.pss\"; attribute = limb; "
                "site hip->location = trans(0cm,0cm,0cm); site knee->location = trans(0cm,0cm,12cm); }}\n"
                "    segment shin{0}{1} {{ psurf = \"shin.pss\"; attribute = limb; "
                "site knee->location = trans(0cm,0cm,0cm); }}\n",
                i, side);
    }
    for (int i = 1; i < kSpine; ++i) {
        if (telescopes(i))
            t += fmt::format(
                "    joint spine{0} {{ connect body{1}.back to body{0}.front; type = R(0,1,0) * R(0,0,1) * T(-1,0,0); "
                "ulimit = (45deg,45deg,4cm); llimit = (-45deg,-45deg,0cm); }}\n",
                i, i - 1);
        else
            t += fmt::format(
                "    joint spine{0} {{ connect body{1}.back to body{0}.front; type = R(0,1,0) * R(0,0,1); "
                "ulimit = (45deg,45deg); llimit = (-45deg,-45deg); }}\n",
                i, i - 1);
    }
    for (int i = 0; i < kSpine; ++i)
        for (const char* side : {"l", "r"}) {
            const char* site = side[0] == 'l' ? "left" : "right";
            t += fmt::format(
                "    joint hip{0}{1} {{ connect body{0}.{2} to thigh{0}{1}.hip; type = R(0,1,0) * R(1,0,0) * R(0,0,1); "
                "displacement = (0deg,-25deg,0deg); }}\n"
                "    joint knee{0}{1} {{ connect thigh{0}{1}.knee to shin{0}{1}.knee; type = R(1,0,0); "
                "displacement = (70deg); ulimit = (150deg); llimit = (0deg); }}\n",
                i, side, site);
        }
    t += "    root = body0.front;\n    location = trans(0cm,10cm,0cm);\n}\n\n";

    // A wave down the spine: each joint sways one way, then the other (a
    // sine along the spine, and pitches alternating from joint to joint, so
    // that the bends cancel out over its length), each
    // half under its own velocity control, the starts staggered along it.
    int m = 0;
    for (int i = 1; i < kSpine; ++i) {
        const double delay = 0.03 * i, wave = 8 * std::sin(2 * kPi * i / 10);
        for (int half = 0; half < 2; ++half) {
            const double sway = half == 0 ? wave : -wave, pitch = (half + i) % 2 ? 1.5 : -1.5;
            const std::string values = telescopes(i)
                                           ? fmt::format("{:.2f}deg,{}deg,{}cm", sway, pitch, half == 0 ? 3 : 1)
                                           : fmt::format("{:.2f}deg,{}deg", sway, pitch);
            t += motion_text(fmt::format("sway{}_{}", i, half), "crawler", "joint", delay + half * 0.9, 0.9,
                             kControls[m++ % 4], fmt::format("(1, {})", joint_goal(fmt::format("spine{}", i), values)));
        }
    }
    // Steps: every hip swings forward then back, the two sides and
    // neighbouring pairs out of phase.
    for (int i = 0; i < kSpine; ++i)
        for (int s = 0; s < 2; ++s) {
            const std::string hip = fmt::format("hip{}{}", i, s ? "r" : "l");
            const double phase = 0.5 * ((i + s) % 2);
            for (int step = 0; step < 2; ++step) {
                const double swing = step == 0 ? 25 : -20;
                t += motion_text(fmt::format("step{}_{}", hip, step), "crawler", "joint", phase + step * 0.75, 0.75,
                                 kControls[m++ % 4],
                                 fmt::format("(1, {})", joint_goal(hip, fmt::format("{}deg,-30deg,{}deg", swing, swing / 5))));
            }
        }
    // The knees: each side's twenty in one motion, then every knee on its own.
    for (const char* side : {"l", "r"}) {
        std::string data = fmt::format("({}", kSpine);
        for (int i = 0; i < kSpine; ++i) data += ", " + joint_goal(fmt::format("knee{}{}", i, side), "50deg");
        t += motion_text(fmt::format("knees_{}", side), "crawler", "joint", 0.2, 0.8, "ease in/ease out", data + ")");
        for (int i = 0; i < kSpine; ++i)
            t += motion_text(fmt::format("knee{}{}_back", i, side), "crawler", "joint", 1.0 + 0.02 * i, 0.8,
                             kControls[m++ % 4], fmt::format("(1, {})", joint_goal(fmt::format("knee{}{}", i, side), "80deg")));
    }
    // The whole figure crawls forward and turns; the lamp swings over it and warms.
    t += motion_text("crawl", "crawler", "figure", 0, kShotSeconds, "constant",
                     "(xyz(0deg,20deg,0deg) * trans(60cm,10cm,-20cm))");
    t += motion_text("swing", "lamp", "figure", 0, kShotSeconds, "decelerate", "(trans(40cm,110cm,-50cm))");
    t += motion_text("warm", "lamp", "light", 0.2, 1.6, "ease in/ease out",
                     "(segmentref((figure)lamp, \"bulb\"), (-1,-1,-1), (1,0.6,0.3))");
    return t;
}

// ------------------------------------------------------------ the shots

struct Shot {
    std::string name;
    SourceManager sources;
    Scene scene;
    std::unique_ptr<Animation> animation;
    std::unique_ptr<ShotRenderer> renderer;
    std::vector<int> frames;
    size_t warnings = 0;
    double coverage = 0;  // share of the primary rays of the middle frame that hit
};

struct Fixture {
    std::unique_ptr<TempFolder> folder;  // figure100's psurfs
    std::unique_ptr<Shot> figure100, demo;
    int repetitions = kRepetitions;
    std::map<std::string, std::map<std::string, double>> counters;  // median counters, by benchmark
    // Median main-thread CPU time / wall time, by benchmark: the main thread
    // renders tiles too, so well below 1 means another process had the CPU.
    std::map<std::string, double> cpu_per_wall;
};
Fixture* g = nullptr;

void check_loaded(const Shot& shot, const DiagnosticSink& sink) {
    if (!sink.has_errors()) return;
    std::fputs(format_diagnostics(sink, shot.sources).c_str(), stderr);
    std::fprintf(stderr, "sequence bench: %s does not load\n", shot.name.c_str());
    std::exit(1);
}

void finish_shot(Shot& shot, DiagnosticSink& sink) {
    check_loaded(shot, sink);
    shot.animation = std::make_unique<Animation>(shot.scene);
    shot.frames = default_frames(*shot.animation, kFps).frames;
    ShotSettings settings;
    settings.width = kWidth;
    settings.height = kHeight;
    settings.spp = kSpp;
    settings.fps = kFps;
    shot.renderer = std::make_unique<ShotRenderer>(shot.scene, *shot.animation, settings, sink);
    shot.warnings = sink.warning_count();
}

std::unique_ptr<Shot> load_figure100(const fs::path& folder) {
    write_psurfs(folder);
    auto shot = std::make_unique<Shot>();
    shot->name = "figure100";
    DiagnosticSink sink;
    shot->scene = load_scene_text((folder / "figure100.env").string(), figure100_text(), LoadOptions{}, shot->sources, sink);
    finish_shot(*shot, sink);
    return shot;
}

std::unique_ptr<Shot> load_demo() {
    auto shot = std::make_unique<Shot>();
    shot->name = "demo";
    DiagnosticSink sink;
    shot->scene = load_scene(kDemoShot, LoadOptions{}, shot->sources, sink);
    finish_shot(*shot, sink);
    return shot;
}

// Seconds spent in each step of one frame.
struct FrameCost {
    double state_at = 0, pose_scene = 0, update = 0, top_commit = 0, render = 0, frame = 0;
    uint64_t rays = 0;
    double pose() const { return state_at + pose_scene + update; }
};

FrameCost pose_times(const peabody::FrameTimes& shot) {
    FrameCost t;
    t.state_at = shot.state_at;
    t.pose_scene = shot.pose_scene;
    t.update = shot.update;
    t.top_commit = shot.top_commit;
    return t;
}

// Posing alone: what ShotRenderer::render does before it traces.
FrameCost pose_frame(Shot& shot, int frame) { return pose_times(shot.renderer->pose(frame)); }

// One frame as `peabody render` renders it, but for writing it; the film is
// freed inside the frame's time, since a sequence pays that every frame too.
// Render is the frame but for posing: camera, lights, tracing, metadata.
FrameCost render_frame(Shot& shot, int frame) {
    const auto start = Clock::now();
    FrameCost t;
    {
        const ShotFrame f = shot.renderer->render(frame);
        benchmark::DoNotOptimize(f.film.rgba.data());
        t = pose_times(f.times);
        t.rays = f.stats.primary_rays + f.stats.shadow_rays;
    }
    t.frame = seconds_since(start);
    t.render = t.frame - t.pose();
    return t;
}

// How much of the image the shot covers: the mean alpha of one untimed
// render of its middle frame.
double coverage(Shot& shot) {
    const Film film = shot.renderer->render(shot.frames[shot.frames.size() / 2]).film;
    double alpha = 0;
    for (size_t p = 0; p < film.pixels(); ++p) alpha += film.rgba[4 * p + 3];
    return alpha / static_cast<double>(film.pixels());
}

// Each counter is a mean per frame (per iteration), in milliseconds.
void set_counters(benchmark::State& state, const FrameCost& sum) {
    auto per_frame_ms = [&](double seconds) { return benchmark::Counter(seconds * 1e3, benchmark::Counter::kAvgIterations); };
    state.counters["state_at_ms"] = per_frame_ms(sum.state_at);
    state.counters["pose_scene_ms"] = per_frame_ms(sum.pose_scene);
    state.counters["update_ms"] = per_frame_ms(sum.update);
    state.counters["top_commit_ms"] = per_frame_ms(sum.top_commit);
    state.counters["pose_ms"] = per_frame_ms(sum.pose());
    if (sum.render > 0) {
        state.counters["render_ms"] = per_frame_ms(sum.render);
        state.counters["Mrays/s"] = benchmark::Counter(static_cast<double>(sum.rays) / 1e6 / sum.render);
    }
}

void add(FrameCost& sum, const FrameCost& t) {
    sum.state_at += t.state_at;
    sum.pose_scene += t.pose_scene;
    sum.update += t.update;
    sum.top_commit += t.top_commit;
    sum.render += t.render;
    sum.frame += t.frame;
    sum.rays += t.rays;
}

// One iteration = one frame; a repetition's iterations are the shot's frames
// in order. The time is the whole frame's.
void bench_sequence(benchmark::State& state, Shot* shot) {
    FrameCost sum;
    size_t next = 0;
    for (auto _ : state) {
        const FrameCost t = render_frame(*shot, shot->frames[next]);
        next = (next + 1) % shot->frames.size();
        add(sum, t);
        state.SetIterationTime(t.frame);
    }
    set_counters(state, sum);
}

// Posing alone, frame after frame with nothing in between: the same work with
// warm caches.
void bench_pose_only(benchmark::State& state, Shot* shot) {
    FrameCost sum;
    size_t next = 0;
    for (auto _ : state) {
        const FrameCost t = pose_frame(*shot, shot->frames[next]);
        next = (next + 1) % shot->frames.size();
        add(sum, t);
        state.SetIterationTime(t.pose());
    }
    set_counters(state, sum);
}

// The shared reporter keeps each median time; this one keeps the median
// counters too. With a single repetition there is no median: that run is it.
class SequenceReporter : public peabody::bench::SummaryReporter {
public:
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const Run& run : runs) {
            if (run.error_occurred) continue;
            const bool single = g->repetitions == 1 && run.run_type == Run::RT_Iteration;
            if (run.aggregate_name != "median" && !single) continue;
            const std::string& name = run.run_name.function_name;
            for (const auto& [counter, value] : run.counters) g->counters[name][counter] = value.value;
            g->cpu_per_wall[name] = run.GetAdjustedCPUTime() / run.GetAdjustedRealTime();
            if (single) median_s[name] = run.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(run.time_unit);
        }
        SummaryReporter::ReportRuns(runs);
    }
};

// --benchmark_repetitions=N, which the explicit count of each benchmark
// would otherwise override.
int repetitions_flag(int argc, char** argv) {
    const std::string_view flag = "--benchmark_repetitions=";
    for (int i = 1; i < argc; ++i)
        if (std::string_view arg = argv[i]; arg.starts_with(flag)) return std::max(1, std::atoi(argv[i] + flag.size()));
    return kRepetitions;
}

void register_benchmarks() {
    for (Shot* shot : {g->figure100.get(), g->demo.get()}) {
        const auto frames = static_cast<benchmark::IterationCount>(shot->frames.size());
        benchmark::RegisterBenchmark(("sequence/" + shot->name).c_str(), bench_sequence, shot)
            ->Unit(benchmark::kMillisecond)
            ->UseManualTime()
            ->Iterations(frames)
            ->Repetitions(g->repetitions)
            ->ReportAggregatesOnly(true);
        benchmark::RegisterBenchmark(("pose_only/" + shot->name).c_str(), bench_pose_only, shot)
            ->Unit(benchmark::kMicrosecond)
            ->UseManualTime()
            ->Iterations(frames * kPoseOnlyPasses)
            ->Repetitions(g->repetitions)
            ->ReportAggregatesOnly(true);
    }
}

// x with `digits` significant digits, in fixed notation (trailing zeros kept).
std::string significant(double x, int digits) {
    if (x == 0 || !std::isfinite(x)) return fmt::format("{:.{}f}", x, digits - 1);
    const int magnitude = static_cast<int>(std::floor(std::log10(std::abs(x))));
    // Rounding can carry into the next power of ten (9.9996 -> 10.00).
    const int decimals = std::max(0, digits - 1 - magnitude);
    std::string text = fmt::format("{:.{}f}", x, decimals);
    const double rounded = std::stod(text);
    if (rounded != 0 && static_cast<int>(std::floor(std::log10(std::abs(rounded)))) > magnitude)
        text = fmt::format("{:.{}f}", x, std::max(0, decimals - 1));
    return text;
}

void print_shot(const Shot& shot) {
    const EmbreeScene& embree = shot.renderer->embree();
    const EmbreeStats& st = embree.stats();
    size_t segments = 0, joints = 0;
    for (const Figure& f : shot.scene.figures) {
        segments += f.segments.size();
        joints += f.joints.size();
    }
    std::printf("%s: %s\n", shot.name.c_str(), shot.name == "demo" ? kDemoShot.c_str() : "generated in memory");
    std::printf(
        "  %zu figures, %zu segments, %zu joints, %zu motions executed, %zu instances, %zu triangles (%zu instanced), "
        "%zu lights%s, %zu warnings\n",
        shot.scene.figures.size(), segments, joints, shot.animation->executed_motions(), embree.instances().size(),
        st.triangles, st.instanced_triangles, embree.lights().size(),
        shot.renderer->default_lighting() ? " (default headlight)" : "", shot.warnings);
    std::printf("  frames %d-%d at %g fps (%zu frames), %dx%d, %d spp, camera %s, %.1f%% of the image covered\n",
                shot.frames.front(), shot.frames.back(), kFps, shot.frames.size(), kWidth, kHeight, kSpp,
                shot.renderer->camera().name == "auto" ? "auto (the framing of the whole shot)"
                                                       : shot.renderer->camera().name.c_str(),
                100 * shot.coverage);
}

struct ShotResult {
    double frame_s = 0, pose_ms = 0, render_ms = 0;
    double fps() const { return 1 / frame_s; }
    double pose_share() const { return pose_ms / (pose_ms + render_ms); }
};

// Prints one shot's medians; nullopt when its results are missing.
std::optional<ShotResult> print_results(const Shot& shot, const std::map<std::string, double>& medians) {
    const std::string seq = "sequence/" + shot.name, pose = "pose_only/" + shot.name;
    if (!medians.count(seq) || !g->counters.count(seq)) return std::nullopt;
    std::map<std::string, double>& c = g->counters[seq];
    ShotResult r{medians.at(seq), c["pose_ms"], c["render_ms"]};
    print_shot(shot);
    std::printf("  frame %.2f ms = %.2f fps: render %.2f ms (%.2f Mrays/s), pose %.4f ms\n", r.frame_s * 1e3, r.fps(),
                r.render_ms, c["Mrays/s"], r.pose_ms);
    std::printf("  pose in the sequence: state_at %.4f + pose_scene %.4f + update %.4f ms (top-level commit %.4f ms)\n",
                c["state_at_ms"], c["pose_scene_ms"], c["update_ms"], c["top_commit_ms"]);
    if (g->counters.count(pose)) {
        std::map<std::string, double>& p = g->counters[pose];
        std::printf("  pose alone (warm):    state_at %.4f + pose_scene %.4f + update %.4f ms (top-level commit %.4f ms) = %.4f ms\n",
                    p["state_at_ms"], p["pose_scene_ms"], p["update_ms"], p["top_commit_ms"], p["pose_ms"]);
    }
    const double cpu = g->cpu_per_wall[seq];
    std::printf("  main-thread CPU / wall: %.2f%s\n", cpu,
                cpu < 0.95 ? " (another process took the CPU: not comparable with an idle run)" : " (idle)");
    std::printf("  pose_share=%s (target < 0.01: %s)\n", significant(r.pose_share(), 4).c_str(),
                r.pose_share() < 0.01 ? "met" : "NOT met");
    return r;
}

bool print_summary(const std::map<std::string, double>& medians) {
    std::printf("threads: %d, %s, each a pass over the shot's frames\n", tbb::info::default_concurrency(),
                g->repetitions == 1 ? "1 repetition" : fmt::format("medians of {} repetitions", g->repetitions).c_str());
    print_results(*g->demo, medians);
    const std::optional<ShotResult> figure = print_results(*g->figure100, medians);
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) == 3) std::printf("load average at the end: %.2f %.2f %.2f\n", load[0], load[1], load[2]);
    if (!figure) {
        std::fprintf(stderr, "sequence: missing results for figure100 (filtered out or failed); no summary\n");
        return false;
    }
    std::printf("sequence: pose_share=%s fps=%s\n", significant(figure->pose_share(), 4).c_str(),
                significant(figure->fps(), 3).c_str());
    return true;
}

}  // namespace

int main(int argc, char** argv) {
    Fixture fixture;
    g = &fixture;
    g->repetitions = repetitions_flag(argc, argv);
    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    const auto start = Clock::now();
    g->folder = std::make_unique<TempFolder>();
    g->figure100 = load_figure100(g->folder->path());
    g->demo = load_demo();
    for (Shot* shot : {g->figure100.get(), g->demo.get()}) shot->coverage = coverage(*shot);
    std::fprintf(stderr, "sequence bench setup: %.1f s\n", seconds_since(start));
    register_benchmarks();
    SequenceReporter reporter;
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::Shutdown();
    return print_summary(reporter.median_s) ? 0 : 1;
}
