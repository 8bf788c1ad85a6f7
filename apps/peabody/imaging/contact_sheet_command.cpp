#include "contact_sheet_command.h"

#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "frame_files.h"
#include "motion/frame_list.h"
#include "render/contact_sheet.h"
#include "render/output_names.h"

namespace peabody::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kPrefix = "peabody contact-sheet";

}  // namespace

int run_contact_sheet(const ContactSheetCliOptions& o) {
    if (!has_frame_field(o.pattern)) {
        std::fprintf(stderr, "%s: error: '%s' has no frame number; put #### or %%04d in it, e.g. shot.####.png\n",
                     kPrefix, o.pattern.c_str());
        return kExitBadInput;
    }
    if (o.output.empty() && o.mp4.empty()) {
        std::fprintf(stderr, "%s: error: nothing to write: give -o SHEET, --mp4 MOVIE or both\n", kPrefix);
        return kExitBadInput;
    }
    ContactSheetOptions sheet_options;
    if (o.columns > 0) sheet_options.columns = o.columns;
    sheet_options.tile_width = o.tile_width;
    sheet_options.gap = o.gap;
    sheet_options.labels = !o.no_labels;
    sheet_options.display = o.display;
    sheet_options.view = o.view;
    // Found before reading a thousand frames, not after.
    if (!o.output.empty()) {
        if (std::string problem = check_contact_sheet_output(o.output, sheet_options); !problem.empty()) {
            std::fprintf(stderr, "%s: error: %s\n", kPrefix, problem.c_str());
            return kExitBadInput;
        }
    }

    const FieldSplit split = split_at_field(o.pattern);
    const auto listed =
        frames_to_read(o.pattern, o.frames_given ? std::optional(o.frames) : std::nullopt, kMaxFrames, kPrefix);
    if (!listed) return kExitBadInput;
    const std::vector<int>& numbers = *listed;

    std::vector<ContactSheetFrame> frames;
    std::vector<int> missing;
    for (int n : numbers) {
        ContactSheetFrame f{expand_frame_pattern(o.pattern, n), frame_label(o.pattern, split, n)};
        std::error_code ec;
        if (!fs::is_regular_file(f.path, ec)) missing.push_back(n);
        frames.push_back(std::move(f));
    }
    if (!missing.empty()) {
        std::fprintf(stderr, "%s: error: %zu of %zu frames of '%s' are missing: %s (first: '%s'); nothing written\n",
                     kPrefix, missing.size(), numbers.size(), o.pattern.c_str(), ranges_text(missing).c_str(),
                     expand_frame_pattern(o.pattern, missing.front()).c_str());
        return kExitBadInput;
    }

    int status = kExitOk;
    if (!o.output.empty()) {
        if (std::string error = write_contact_sheet(frames, sheet_options, o.output); !error.empty()) {
            std::fprintf(stderr, "%s: error: %s\n", kPrefix, error.c_str());
            status = kExitFailure;
        } else if (!o.quiet) {
            std::printf("wrote %s (%zu frames)\n", o.output.c_str(), frames.size());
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
            if (std::string error = write_movie(frames, movie_options, ffmpeg, o.mp4); !error.empty()) {
                std::fprintf(stderr, "%s: error: %s\n", kPrefix, error.c_str());
                status = kExitFailure;
            } else if (!o.quiet) {
                std::printf("wrote %s (%zu frames at %g fps)\n", o.mp4.c_str(), frames.size(), o.fps);
            }
        }
    }
    std::fflush(stdout);
    return status;
}

}  // namespace peabody::cli
