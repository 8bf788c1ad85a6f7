// The files of a rendered sequence on disk: which frames a pattern such as
// out/shot.####.exr names, and how they are labelled and listed. Shared by
// `peabody contact-sheet` and `peabody relight`.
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

// The frames whose files exist, by number: every file in the pattern's
// folder that the pattern expands to for some frame, sorted. Sets `error`
// when there is none, or when the field is in a folder name.
std::vector<int> frames_on_disk(const std::string& pattern, const FieldSplit& split, std::string& error);

// The frames to read through `pattern`: the --frames list `frames` when
// given (at most `max_frames`), else every frame on disk. On error prints it
// (a --frames error with a caret, any other as "PREFIX: error: ...") and
// returns nothing.
std::optional<std::vector<int>> frames_to_read(const std::string& pattern, const std::optional<std::string>& frames,
                                               size_t max_frames, const char* prefix);

// "3, 5-7, 12": runs of consecutive frames, for listing missing ones.
std::string ranges_text(const std::vector<int>& frames);

}  // namespace peabody::cli
