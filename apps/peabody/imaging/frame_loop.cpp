#include "frame_loop.h"

#include <fmt/chrono.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>

#include "cli_common.h"
#include "core/posing.h"
#include "interrupt.h"
#include "motion/frame_list.h"
#include "render/fault_point.h"
#include "render/output_names.h"

namespace peabody::cli {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

RenderCamera FrameCamera::at(const PosedScene& posed, int width, int height) const {
    RenderCamera camera;
    camera.camera_to_world = kind == SceneCamera ? posed.cameras[index].global : fixed;
    camera.width = width;
    camera.height = height;
    camera.fov = fov;
    return camera;
}

std::string frames_text(const std::vector<int>& frames) {
    std::string s;
    for (size_t i = 0; i < frames.size(); ++i) {
        if (i == 8 && frames.size() > 10) return s + fmt::format(", ... ({} in all)", frames.size());
        s += (i ? ", " : "") + std::to_string(frames[i]);
    }
    return s;
}

int render_frames(FrameJob& job, const std::vector<int>& frames) {
    const bool sequence = frames.size() > 1;
    InterruptGuard interrupt;
    job.settings.cancel = &interrupt.flag();
    Progress progress(job.progress, frames.size());
    // Frames with nothing on disk: not rendered, or no output written.
    std::vector<int> failed;
    // By output pattern: the traced frames it could not be written for (it
    // was written for the others).
    std::vector<std::vector<int>> not_written(job.outputs.size());
    size_t rendered = 0, skipped = 0, traced = 0;  // rendered: traced and written to some output
    double mrays_sum = 0;
    int exit_status = kExitOk;
    const auto run_start = std::chrono::steady_clock::now();
    if (std::string problem = fault_point_problem(frames); !problem.empty()) {
        std::fprintf(stderr, "peabody render: error: %s\n", problem.c_str());
        return kExitBadInput;
    }
    if (job.resume) {
        // What a killed run on this host left half-written goes first.
        std::vector<std::string> outputs;
        for (int frame : frames)
            for (const std::string& pattern : job.outputs) outputs.push_back(expand_frame_pattern(pattern, frame));
        remove_stale_temporaries(outputs);
    }
    for (int frame : frames) {
        if (interrupt.interrupted()) break;
        const auto frame_start = std::chrono::steady_clock::now();
        FrameReport report;
        report.frame = frame;
        report.time = frame_time(frame, job.fps);
        for (const std::string& pattern : job.outputs) report.outputs.push_back(expand_frame_pattern(pattern, frame));
        if (job.resume && std::all_of(report.outputs.begin(), report.outputs.end(), [&](const std::string& p) {
                return image_complete(p, frame, job.width, job.height, job.meta.fingerprint);
            })) {
            report.status = "skipped";
            ++skipped;
            progress.report(report);
            // A sequence says so in its summary line; one frame here.
            if (!sequence && !job.quiet && job.progress != ProgressMode::Json)
                for (const std::string& path : report.outputs)
                    std::printf("skipped %s: already written (--resume)\n", path.c_str());
            continue;
        }
        fault_point("before-frame", frame);
        // The frame is posed directly at its time: never by stepping.
        const PosedScene posed = pose_scene(job.scene, job.animation.state_at(report.time));
        job.embree.update(posed);
        const RenderCamera camera = job.camera.at(posed, job.width, job.height);
        std::vector<RenderLight> lights = job.embree.lights();
        if (job.default_lighting) lights.push_back(default_light(camera));
        if (std::string problem = check_render_extent(job.embree, lights, camera); !problem.empty()) {
            progress.interrupt_line();
            std::fprintf(stderr, "peabody render: error: frame %d: %s\n", frame, problem.c_str());
            report.status = "failed";
            report.error = problem;
            failed.push_back(frame);
            exit_status = sequence ? kExitFailure : kExitBadInput;
            progress.report(report);
            continue;
        }
        job.settings.frame = static_cast<uint32_t>(frame);
        RenderStats stats;
        Film film = render_image(job.embree, lights, camera, job.settings, &stats);
        if (interrupt.interrupted()) break;  // an unfinished film is never written

        job.meta.frame = frame;
        job.meta.time = report.time;
        job.meta.world_to_camera = camera.world_to_camera_exr();
        job.meta.world_to_ndc = camera.world_to_ndc();
        job.meta.render_seconds = stats.seconds;
        // The colours as evaluated at this frame, which relighting scales from.
        job.meta.lights.clear();
        for (const RenderLight& l : lights) job.meta.lights.push_back(LightRecord{l.name, l.color, l.ambient});
        if (job.meta.stamped) job.meta.date_time = fmt::format("{:%Y:%m:%d %H:%M:%S}", fmt::localtime(std::time(nullptr)));
        report.mrays_per_s = (stats.primary_rays + stats.shadow_rays) / std::max(stats.seconds, 1e-9) / 1e6;
        // Under --progress json stdout carries JSON only.
        const bool chatty = !sequence && !job.quiet && job.progress != ProgressMode::Json;
        if (chatty)
            std::printf("rendered %dx%d, %d spp, %zu light%s, camera %s: %.2f s, %.1f Mrays/s on %d threads\n",
                        job.width, job.height, job.settings.spp, lights.size(), lights.size() == 1 ? "" : "s",
                        job.camera.name.c_str(), stats.seconds, report.mrays_per_s, job.threads);
        report.status = "rendered";
        ++traced;
        bool any_written = false;
        for (size_t i = 0; i < report.outputs.size(); ++i) {
            const std::string& path = report.outputs[i];
            std::string error = write_image(path, film, job.meta, job.image_options);
            if (error.empty()) {
                any_written = true;
                if (chatty) std::printf("wrote %s\n", path.c_str());
                continue;
            }
            not_written[i].push_back(frame);
            progress.interrupt_line();
            if (sequence) error = fmt::format("frame {}: {}", frame, error);
            std::fprintf(stderr, "peabody render: error: %s\n", error.c_str());
            report.status = "failed";
            report.error = report.error.empty() ? error : report.error + "; " + error;
        }
        if (report.status == "failed" && exit_status == kExitOk) exit_status = kExitFailure;
        if (any_written) {
            ++rendered;
            mrays_sum += report.mrays_per_s;
        } else {
            failed.push_back(frame);
        }
        report.seconds = seconds_since(frame_start);
        progress.report(report);
    }
    progress.finish();
    std::fflush(stdout);

    if (interrupt.interrupted()) {
        std::fprintf(stderr,
                     "peabody render: interrupted by signal %d after %zu of %zu frames; no partial image was written "
                     "(--resume continues)\n",
                     interrupt.signal_number(), rendered + skipped, frames.size());
        return 128 + interrupt.signal_number();
    }
    if (sequence && !job.quiet && job.progress != ProgressMode::Json) {
        const double total = seconds_since(run_start);
        std::printf("rendered %zu frame%s%s of %zu, %dx%d, %d spp, camera %s: %.2f s, %.2f frames/s, %.1f Mrays/s\n",
                    rendered, rendered == 1 ? "" : "s",
                    skipped ? fmt::format(" ({} skipped: already written)", skipped).c_str() : "", frames.size(),
                    job.width, job.height, job.settings.spp, job.camera.name.c_str(), total,
                    rendered / std::max(total, 1e-9), rendered ? mrays_sum / static_cast<double>(rendered) : 0.0);
    }
    // With several outputs, when one could not be written for some frame:
    // which outputs hold which of the traced frames, what was written on
    // stdout, what was not on stderr. (With one output that is the list of
    // failed frames below.)
    const bool any_unwritten =
        std::any_of(not_written.begin(), not_written.end(), [](const std::vector<int>& f) { return !f.empty(); });
    if (sequence && job.outputs.size() > 1 && any_unwritten) {
        for (size_t i = 0; i < job.outputs.size(); ++i) {
            const size_t written = traced - not_written[i].size();
            if (written > 0 && !job.quiet && job.progress != ProgressMode::Json)
                std::printf("wrote %s for %zu of %zu frame%s\n", job.outputs[i].c_str(), written, traced,
                            traced == 1 ? "" : "s");
        }
        std::fflush(stdout);
        for (size_t i = 0; i < job.outputs.size(); ++i)
            if (!not_written[i].empty())
                std::fprintf(stderr, "peabody render: error: %s not written for %zu of %zu frame%s: %s\n",
                             job.outputs[i].c_str(), not_written[i].size(), traced, traced == 1 ? "" : "s",
                             frames_text(not_written[i]).c_str());
    }
    if (!failed.empty() && sequence)
        std::fprintf(stderr, "peabody render: error: %zu frame%s failed: %s\n", failed.size(),
                     failed.size() == 1 ? "" : "s", frames_text(failed).c_str());
    std::fflush(stdout);
    return exit_status;
}

}  // namespace peabody::cli
