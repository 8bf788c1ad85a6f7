#include "frame_files.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <filesystem>

#include "core/error.h"
#include "motion/frame_list.h"
#include "render/output_names.h"

namespace peabody::cli {

namespace fs = std::filesystem;

// The text before and after the frame field of `pattern`. Found by
// comparing the pattern with its expansion for frame 0, which differs
// exactly at the field (its first and last characters are '#', '%' or 'd',
// never the digit '0'): expand_frame_pattern stays the one definition of a
// field.
FieldSplit split_at_field(const std::string& pattern) {
    const std::string zero = expand_frame_pattern(pattern, 0);
    size_t start = 0;
    while (start < pattern.size() && start < zero.size() && pattern[start] == zero[start]) ++start;
    size_t tail = 0;
    while (tail < pattern.size() - start && tail < zero.size() - start &&
           pattern[pattern.size() - 1 - tail] == zero[zero.size() - 1 - tail])
        ++tail;
    return {pattern.substr(0, start), pattern.substr(pattern.size() - tail)};
}

std::string frame_label(const std::string& pattern, const FieldSplit& split, int frame) {
    const std::string name = expand_frame_pattern(pattern, frame);
    return name.substr(split.before.size(), name.size() - split.before.size() - split.after.size());
}

std::vector<int> frames_option(const std::string& text, size_t max_frames) {
    FrameList list = parse_frame_list(text, max_frames);
    if (!list.ok()) throw Error::in_option("--frames", text, list.error_offset, list.error);
    return std::move(list.frames);
}

// The frames whose files exist, by number: every file in the pattern's
// folder that the pattern expands to for some frame.
std::vector<int> frames_on_disk(const std::string& pattern, const FieldSplit& split) {
    if (split.after.find('/') != std::string::npos)
        throw input_error(
            fmt::format("'{}': the frame number is in a folder name; give the frames with --frames", pattern));
    const size_t slash = split.before.rfind('/');
    const fs::path folder = slash == std::string::npos ? fs::path(".") : fs::path(split.before.substr(0, slash + 1));
    const std::string head = slash == std::string::npos ? split.before : split.before.substr(slash + 1);
    std::vector<int> frames;
    std::error_code ec;
    for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= head.size() + split.after.size() || name.rfind(head, 0) != 0 ||
            name.compare(name.size() - split.after.size(), split.after.size(), split.after) != 0)
            continue;
        const char* first = name.data() + head.size();
        const char* last = name.data() + name.size() - split.after.size();
        int frame = 0;
        auto [ptr, rc] = std::from_chars(first, last, frame);
        if (rc != std::errc() || ptr != last) continue;
        // Round-trip, so that shot.42.png is not frame 42 of shot.####.png.
        if (fs::path(expand_frame_pattern(pattern, frame)).filename() != name) continue;
        if (fs::is_regular_file(it->path(), ec)) frames.push_back(frame);
    }
    std::sort(frames.begin(), frames.end());
    if (frames.empty()) throw input_error(fmt::format("no file matches '{}'", pattern));
    return frames;
}

std::string ranges_text(const std::vector<int>& frames) {
    std::string s;
    for (size_t i = 0; i < frames.size();) {
        size_t j = i;
        while (j + 1 < frames.size() && frames[j + 1] == frames[j] + 1) ++j;
        s +=
            (s.empty() ? "" : ", ") + (j == i ? std::to_string(frames[i]) : fmt::format("{}-{}", frames[i], frames[j]));
        i = j + 1;
    }
    return s;
}

std::vector<int> frames_to_read(const std::string& pattern, const std::optional<std::string>& frames,
                                size_t max_frames) {
    return frames ? frames_option(*frames, max_frames) : frames_on_disk(pattern, split_at_field(pattern));
}

}  // namespace peabody::cli
