#include "contact_sheet_command.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/error.h"
#include "frame_files.h"
#include "motion/frame_list.h"
#include "render/contact_sheet.h"
#include "render/output_names.h"

namespace peabody::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "peabody contact-sheet";

// The sheet, the movie or both; returns the exit status. Bad input (the
// pattern, the outputs, missing frames) throws before anything is written;
// a sheet or movie that cannot be written is reported, and the other is
// still made.
int make_sheet(const ContactSheetCliOptions& o) {
    if (!has_frame_field(o.pattern))
        throw input_error(
            fmt::format("'{}' has no frame number; put #### or %04d in it, e.g. shot.####.png", o.pattern));
    if (o.output.empty() && o.mp4.empty()) throw input_error("nothing to write: give -o SHEET, --mp4 MOVIE or both");
    ContactSheetOptions sheet_options;
    if (o.columns > 0) sheet_options.columns = o.columns;
    sheet_options.tile_width = o.tile_width;
    sheet_options.gap = o.gap;
    sheet_options.labels = !o.no_labels;
    sheet_options.display = o.display;
    sheet_options.view = o.view;
    // Found before reading a thousand frames, not after.
    if (!o.output.empty()) check_contact_sheet_output(o.output, sheet_options);

    const FieldSplit split = split_at_field(o.pattern);
    const std::vector<int> numbers =
        frames_to_read(o.pattern, o.frames_given ? std::optional(o.frames) : std::nullopt, kMaxFrames);

    std::vector<ContactSheetFrame> frames;
    std::vector<int> missing;
    for (int n : numbers) {
        ContactSheetFrame f{expand_frame_pattern(o.pattern, n), frame_label(o.pattern, split, n)};
        std::error_code ec;
        if (!fs::is_regular_file(f.path, ec)) missing.push_back(n);
        frames.push_back(std::move(f));
    }
    if (!missing.empty())
        throw input_error(fmt::format("{} of {} frames of '{}' are missing: {} (first: '{}'); nothing written",
                                      missing.size(), numbers.size(), o.pattern, ranges_text(missing),
                                      expand_frame_pattern(o.pattern, missing.front())));

    int status = kExitOk;
    if (!o.output.empty()) {
        try {
            write_contact_sheet(frames, sheet_options, o.output);
            if (!o.quiet) std::printf("wrote %s (%zu frames)\n", o.output.c_str(), frames.size());
        } catch (const Error& e) {
            report_error(kPrefix, e);
            status = kExitFailure;
        }
    }
    if (!o.mp4.empty()) {
        const char* path = std::getenv("PATH");
        const std::string ffmpeg = find_executable("ffmpeg", path ? path : "");
        if (ffmpeg.empty()) {
            // The sheet is the main product; a machine without ffmpeg still gets it.
            std::fprintf(stderr, "%s: warning: ffmpeg not found; no MP4 written\n", kPrefix);
        } else {
            MovieOptions movie_options;
            movie_options.fps = o.fps;
            movie_options.display = o.display;
            movie_options.view = o.view;
            try {
                write_movie(frames, movie_options, ffmpeg, o.mp4);
                if (!o.quiet) std::printf("wrote %s (%zu frames at %g fps)\n", o.mp4.c_str(), frames.size(), o.fps);
            } catch (const Error& e) {
                report_error(kPrefix, e);
                status = kExitFailure;
            }
        }
    }
    std::fflush(stdout);
    return status;
}

}  // namespace

int run_contact_sheet(const ContactSheetCliOptions& o) {
    return run_reporting(kPrefix, [&] { return make_sheet(o); });
}

}  // namespace peabody::cli
