// Progress of a sequence render (docs/rendering.md "Sequences").
//
//   bar   one line on stderr, redrawn: frame n/N, elapsed, ETA, rays/s
//   json  one JSON object per finished frame on stdout, for farm managers
//   none  nothing
//
// "auto" is the bar when stderr is a terminal and nothing otherwise, so logs
// and pipes stay clean unless a format is asked for.
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace peabody::cli {

enum class ProgressMode { None, Bar, Json };

// The mode for --progress NAME (auto, bar, json, none).
ProgressMode progress_mode_named(const std::string& name);

struct FrameReport {
    int frame = 0;
    double time = 0;     // seconds in the shot
    std::string status;  // "rendered", "skipped" (--resume) or "failed"
    double seconds = 0;  // posing, tracing and writing this frame
    double mrays_per_s = 0;
    std::vector<std::string> outputs;
    std::string error;  // for "failed"
};

class Progress {
public:
    Progress(ProgressMode mode, size_t total);
    void report(const FrameReport& frame);
    void finish();  // ends the bar's line
    // Before a message on stderr: moves off the bar's line so neither is garbled.
    void interrupt_line();

private:
    double elapsed() const;
    double eta() const;  // from the frames rendered so far; skipped ones cost nothing

    ProgressMode mode_;
    size_t total_, done_ = 0, rendered_ = 0;
    bool bar_drawn_ = false;
    double rendered_seconds_ = 0;
    std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace peabody::cli
