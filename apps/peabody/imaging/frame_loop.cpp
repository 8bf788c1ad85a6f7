#include "frame_loop.h"

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <memory>
#include <optional>

#include "cli_common.h"
#include "core/error.h"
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

std::string frames_text(const std::vector<int>& frames) {
    std::string s;
    for (size_t i = 0; i < frames.size(); ++i) {
        if (i == 8 && frames.size() > 10) return s + fmt::format(", ... ({} in all)", frames.size());
        s += (i ? ", " : "") + std::to_string(frames[i]);
    }
    return s;
}

int render_frames(const FrameJob& job, const std::vector<int>& frames) {
    const bool sequence = frames.size() > 1;
    const ShotSettings& settings = job.shot.settings();
    InterruptGuard interrupt;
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
    try {
        check_fault_points(frames);
    } catch (const Error& e) {
        return report_error(job.command, e);
    }
    if (job.resume) {
        // What a killed run on this host left half-written goes first.
        std::vector<std::string> outputs;
        for (int frame : frames)
            for (const std::string& pattern : job.outputs) outputs.push_back(expand_frame_pattern(pattern, frame));
        remove_stale_temporaries(outputs);
    }
    // A traced frame's outputs are written on a oneTBB worker while the next
    // frame is posed and traced: encoding and writing an image (the colour
    // transform, zlib, fsync) is serial work that would otherwise leave the
    // other cores idle. Two frames' results alternate, each film reused; at
    // most one write is in flight, and its frame is reported (progress,
    // messages) before anything about a later frame, so the output reads as
    // if frames were written one after another.
    ImageWriter writer(job.image_options);
    std::array<std::unique_ptr<ShotFrame>, 2> shots{std::make_unique<ShotFrame>(), std::make_unique<ShotFrame>()};
    size_t next_shot = 0;
    struct Writing {
        bool active = false;
        ShotFrame* shot = nullptr;  // its metadata takes each output's fingerprint in turn
        FrameReport report;
        std::chrono::steady_clock::time_point frame_start;
        bool chatty = false;
        std::vector<std::optional<Error>> errors;  // by output: why it was not written
    } writing;
    tbb::task_group writes;
    // Waits for the write in flight, then reports its frame.
    auto finish_writing = [&] {
        if (!writing.active) return;
        writes.wait();
        writing.active = false;
        FrameReport& report = writing.report;
        bool any_written = false;
        for (size_t i = 0; i < report.outputs.size(); ++i) {
            if (!writing.errors[i]) {
                any_written = true;
                if (writing.chatty) std::printf("wrote %s\n", report.outputs[i].c_str());
                continue;
            }
            // One output not written stops neither the frame's others nor
            // the frames after.
            not_written[i].push_back(report.frame);
            progress.interrupt_line();
            const Error error =
                sequence ? writing.errors[i]->within(fmt::format("frame {}: ", report.frame)) : *writing.errors[i];
            report_error(job.command, error);
            report.status = "failed";
            report.error = report.error.empty() ? error.what() : report.error + "; " + error.what();
        }
        if (report.status == "failed" && exit_status == kExitOk) exit_status = kExitFailure;
        if (any_written) {
            ++rendered;
            mrays_sum += report.mrays_per_s;
        } else {
            failed.push_back(report.frame);
        }
        report.seconds = seconds_since(writing.frame_start);
        progress.report(report);
    };
    for (int frame : frames) {
        if (interrupt.interrupted()) break;
        const auto frame_start = std::chrono::steady_clock::now();
        FrameReport report;
        report.frame = frame;
        report.time = frame_time(frame, settings.fps);
        for (const std::string& pattern : job.outputs) report.outputs.push_back(expand_frame_pattern(pattern, frame));
        // Each output is compared with its own fingerprint: what changes
        // its file, whatever the other outputs are.
        bool complete = job.resume;
        for (size_t i = 0; complete && i < report.outputs.size(); ++i)
            complete = image_complete(report.outputs[i], frame, settings.width, settings.height, job.fingerprints[i]);
        if (complete) {
            finish_writing();
            report.status = "skipped";
            ++skipped;
            progress.report(report);
            // A sequence says so in its summary line; one frame here.
            if (!sequence && !job.quiet && job.progress != ProgressMode::Json)
                for (const std::string& path : report.outputs)
                    std::printf("skipped %s: already written (--resume)\n", path.c_str());
            continue;
        }
        // The test hook's stop finds the frames before this one on disk.
        if (fault_point_armed("before-frame", frame)) finish_writing();
        fault_point("before-frame", frame);
        ShotFrame& shot = *shots[next_shot];
        try {
            job.shot.render(frame, shot, &interrupt.flag());
        } catch (const std::exception& e) {
            // Whatever posing, Embree or tracing threw fails this frame only.
            finish_writing();
            const Error error = as_error(e);
            progress.interrupt_line();
            const int status = report_error(job.command, error.within(fmt::format("frame {}: ", frame)));
            report.status = "failed";
            report.error = error.what();
            failed.push_back(frame);
            // One frame refused for its input is bad input; in a sequence
            // it is one failed frame among others.
            exit_status = sequence ? kExitFailure : status;
            progress.report(report);
            continue;
        }
        finish_writing();
        // An unfinished film is never written, nor is a finished one once a
        // signal asked to stop (it may have come while the previous frame
        // was being written).
        if (interrupt.interrupted()) break;

        ImageMetadata& meta = shot.metadata;
        meta.stamped = job.stamp;
        if (job.stamp) meta.date_time = fmt::format("{:%Y:%m:%d %H:%M:%S}", fmt::localtime(std::time(nullptr)));
        const RenderStats& stats = shot.stats;
        report.mrays_per_s = (stats.primary_rays + stats.shadow_rays) / std::max(stats.seconds, 1e-9) / 1e6;
        // Under --progress json stdout carries JSON only.
        const bool chatty = !sequence && !job.quiet && job.progress != ProgressMode::Json;
        const size_t lights = meta.lights.size();
        if (chatty)
            std::printf("rendered %dx%d, %d spp, %zu light%s, camera %s: %.2f s, %.1f Mrays/s on %d threads\n",
                        settings.width, settings.height, settings.spp, lights, lights == 1 ? "" : "s",
                        job.shot.camera().name.c_str(), stats.seconds, report.mrays_per_s, job.threads);
        report.status = "rendered";
        ++traced;
        writing.active = true;
        writing.shot = &shot;
        writing.report = std::move(report);
        writing.frame_start = frame_start;
        writing.chatty = chatty;
        writing.errors.assign(writing.report.outputs.size(), std::nullopt);
        writes.run([&writer, &writing, &job] {
            for (size_t i = 0; i < writing.report.outputs.size(); ++i) {
                try {
                    writing.shot->metadata.fingerprint = job.fingerprints[i];
                    writer.write(writing.report.outputs[i], writing.shot->film, writing.shot->metadata);
                } catch (const std::exception& e) {
                    writing.errors[i] = as_error(e);
                }
            }
        });
        next_shot = 1 - next_shot;
    }
    finish_writing();
    progress.finish();
    std::fflush(stdout);

    if (interrupt.interrupted()) {
        std::fprintf(stderr,
                     "%s: interrupted by signal %d after %zu of %zu frames; no partial image was written "
                     "(--resume continues)\n",
                     job.command, interrupt.signal_number(), rendered + skipped, frames.size());
        return 128 + interrupt.signal_number();
    }
    if (sequence && !job.quiet && job.progress != ProgressMode::Json) {
        const double total = seconds_since(run_start);
        std::printf("rendered %zu frame%s%s of %zu, %dx%d, %d spp, camera %s: %.2f s, %.2f frames/s, %.1f Mrays/s\n",
                    rendered, rendered == 1 ? "" : "s",
                    skipped ? fmt::format(" ({} skipped: already written)", skipped).c_str() : "", frames.size(),
                    settings.width, settings.height, settings.spp, job.shot.camera().name.c_str(), total,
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
                std::fprintf(stderr, "%s: error: %s not written for %zu of %zu frame%s: %s\n", job.command,
                             job.outputs[i].c_str(), not_written[i].size(), traced, traced == 1 ? "" : "s",
                             frames_text(not_written[i]).c_str());
    }
    if (!failed.empty() && sequence)
        std::fprintf(stderr, "%s: error: %zu frame%s failed: %s\n", job.command, failed.size(),
                     failed.size() == 1 ? "" : "s", frames_text(failed).c_str());
    std::fflush(stdout);
    return exit_status;
}

}  // namespace peabody::cli
