#include "motion/frame_list.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <unordered_set>

#include <fmt/format.h>

#include "motion/animation.h"

namespace peabody {

namespace {

class Reader {
public:
    Reader(std::string_view text, size_t max_frames) : text_(text), max_frames_(max_frames) {}

    FrameList run() {
        FrameList out;
        std::unordered_set<int> seen;
        try {
            if (text_.empty()) fail("expected frames such as 1-120, 1-120:10 or 1,5,9");
            while (true) {
                const long first = number("a frame number");
                long last = first, step = 1;
                bool range = false, stepped = false;
                if (peek('-')) {
                    range = true;
                    ++pos_;
                    const size_t at = pos_;
                    last = number("the last frame of the range");
                    if (last < first)
                        fail_at(at, fmt::format("the range ends at {} before it starts at {}", last, first));
                }
                if (peek(':')) {
                    stepped = true;
                    ++pos_;
                    const size_t at = pos_;
                    step = number("the step of the range");
                    if (step < 1) fail_at(at, "the step of a range must be at least 1");
                }
                // Counted before listing, so a typo like 1-20000000 fails at once.
                if (out.frames.size() + static_cast<size_t>((last - first) / step + 1) > max_frames_)
                    fail_at(0, fmt::format("more than {} frames (the limit frames); split the sequence", max_frames_));
                for (long f = first; f <= last; f += step)
                    if (seen.insert(static_cast<int>(f)).second) out.frames.push_back(static_cast<int>(f));
                if (pos_ == text_.size()) break;
                if (!peek(',')) {
                    // Only what could still follow: a step ends a range.
                    const char* expected = stepped ? "',' after the step"
                                           : range ? "',' or ':' after the range"
                                                   : "',', '-' or ':' after a frame number";
                    fail(fmt::format("expected {}, found '{}'", expected, text_[pos_]));
                }
                ++pos_;
            }
        } catch (const FrameList& error) {
            return error;
        }
        return out;
    }

private:
    bool peek(char c) const { return pos_ < text_.size() && text_[pos_] == c; }

    long number(const char* what) {
        const size_t start = pos_;
        long value = 0;
        while (pos_ < text_.size() && std::isdigit(static_cast<unsigned char>(text_[pos_]))) {
            value = value * 10 + (text_[pos_] - '0');
            if (value > std::numeric_limits<int>::max()) fail_at(start, "frame numbers go up to 2147483647");
            ++pos_;
        }
        if (pos_ == start) fail(fmt::format("expected {}", what));
        return value;
    }

    [[noreturn]] void fail(std::string message) { fail_at(pos_, std::move(message)); }
    [[noreturn]] void fail_at(size_t at, std::string message) {
        FrameList error;
        error.error = std::move(message);
        error.error_offset = at;
        throw error;
    }

    std::string_view text_;
    size_t max_frames_;
    size_t pos_ = 0;
};

}  // namespace

FrameList parse_frame_list(std::string_view text, size_t max_frames) { return Reader(text, max_frames).run(); }

FrameList frames_spanning(double t0, double t1, double fps, size_t max_frames) {
    FrameList out;
    // A frame time computed as f / fps may land a hair off the motion's end:
    // a tolerance keeps 2.5 s at 24 fps ending at frame 60, not 61.
    const double eps = 1e-9;
    const double first = std::max(0.0, std::floor(t0 * fps + eps)), last = std::ceil(t1 * fps - eps);
    if (last < first) {
        out.error = fmt::format("the motions end at {:g} s, before frame 0; give --frames", t1);
        return out;
    }
    if (!std::isfinite(last) || last > std::numeric_limits<int>::max() ||
        last - first + 1 > static_cast<double>(max_frames)) {
        out.error = fmt::format(
            "the motions span {:g} s to {:g} s, more than {} frames (the limit frames) at {:g} fps; give --frames", t0,
            t1, max_frames, fps);
        return out;
    }
    for (double f = first; f <= last; ++f) out.frames.push_back(static_cast<int>(f));
    return out;
}

FrameList default_frames(const Animation& animation, double fps, size_t max_frames) {
    if (!animation.span()) {
        FrameList still;
        still.frames = {1};
        return still;
    }
    return frames_spanning(animation.span()->first, animation.span()->second, fps, max_frames);
}

}  // namespace peabody
