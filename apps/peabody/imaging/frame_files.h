// The frames of a sequence: those a --frames list names, the files on disk
// a pattern such as out/shot.####.exr names, and how they are labelled and
// listed. Shared by `peabody render`, `golden`, `contact-sheet` and
// `relight`.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace peabody::cli {

// The text before and after the frame field of `pattern`.
struct FieldSplit {
    std::string before, after;
};

FieldSplit split_at_field(const std::string& pattern);

// The frame number as the file name writes it: "0042" for ####.
std::string frame_label(const std::string& pattern, const FieldSplit& split, int frame);

// The frames of the --frames list `text`, at most `max_frames`. Throws an
// input Error pointing into the text.
std::vector<int> frames_option(const std::string& text, size_t max_frames);

// The frames whose files exist, by number: every file in the pattern's
// folder that the pattern expands to for some frame, sorted. Throws an
// input Error when there is none, or when the field is in a folder name.
std::vector<int> frames_on_disk(const std::string& pattern, const FieldSplit& split);

// The frames to read through `pattern`: the --frames list `frames` when
// given (at most `max_frames`), else every frame on disk. Throws as
// frames_option and frames_on_disk.
std::vector<int> frames_to_read(const std::string& pattern, const std::optional<std::string>& frames,
                                size_t max_frames);

// "3, 5-7, 12": runs of consecutive frames, for listing missing ones.
std::string ranges_text(const std::vector<int>& frames);

}  // namespace peabody::cli
