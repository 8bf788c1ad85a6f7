// The frames of a sequence as given to --frames (docs/motion.md): single
// frames `7`, ranges `1-120`, ranges with a step `1-120:10`, and
// comma-separated lists of these, `1-10,20,30-40:5`.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace peabody {

class Animation;

// A sequence too long to be meant: 10 hours at 30 fps is about 1e6 frames.
inline constexpr size_t kMaxFrames = 10'000'000;

struct FrameList {
    std::vector<int> frames;  // in the order written, each frame once
    // On error: the message and the byte offset in the text it points at.
    std::string error;
    size_t error_offset = 0;
    bool ok() const { return error.empty(); }
};

// More than `max_frames` frames is an error (the limit frames).
FrameList parse_frame_list(std::string_view text, size_t max_frames = kMaxFrames);

// The time of frame f at `fps` frames per second: f / fps (docs/motion.md).
inline double frame_time(int frame, double fps) { return frame / fps; }

// Every frame whose time lies in [t0, t1], widened to whole frames: from
// floor(t0 * fps) to ceil(t1 * fps), and never before frame 0.
FrameList frames_spanning(double t0, double t1, double fps, size_t max_frames = kMaxFrames);

// The frames a shot is rendered at unless others are asked for: every frame
// its motions span at `fps` (frames_spanning), or frame 1 when it has no
// motion.
FrameList default_frames(const Animation& animation, double fps, size_t max_frames = kMaxFrames);

}  // namespace peabody
