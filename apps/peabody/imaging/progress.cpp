#include "progress.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <nlohmann/json.hpp>

namespace peabody::cli {

namespace {

std::string clock_text(double seconds) {
    const long s = static_cast<long>(seconds + 0.5);
    return s >= 3600 ? fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
                     : fmt::format("{}:{:02}", s / 60, s % 60);
}

}  // namespace

ProgressMode progress_mode_named(const std::string& name) {
    if (name == "bar") return ProgressMode::Bar;
    if (name == "json") return ProgressMode::Json;
    if (name == "auto") return ::isatty(2) ? ProgressMode::Bar : ProgressMode::None;
    return ProgressMode::None;
}

Progress::Progress(ProgressMode mode, size_t total) : mode_(mode), total_(total) {}

double Progress::elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

double Progress::eta() const {
    if (rendered_ == 0) return 0;
    return rendered_seconds_ / static_cast<double>(rendered_) * static_cast<double>(total_ - done_);
}

void Progress::report(const FrameReport& f) {
    ++done_;
    if (f.status == "rendered") {
        ++rendered_;
        rendered_seconds_ += f.seconds;
    }
    if (mode_ == ProgressMode::Json) {
        nlohmann::ordered_json j{{"frame", f.frame},     {"time", f.time},  {"status", f.status},
                                 {"done", done_},        {"total", total_}, {"seconds", f.seconds},
                                 {"elapsed", elapsed()}, {"eta", eta()},    {"mrays_per_s", f.mrays_per_s},
                                 {"outputs", f.outputs}};
        if (!f.error.empty()) j["error"] = f.error;
        std::printf("%s\n", j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
        std::fflush(stdout);
    } else if (mode_ == ProgressMode::Bar) {
        constexpr int kWidth = 24;
        const int filled = static_cast<int>(kWidth * done_ / std::max<size_t>(total_, 1));
        std::string bar =
            std::string(static_cast<size_t>(filled), '#') + std::string(static_cast<size_t>(kWidth - filled), '-');
        std::string line = fmt::format("\r[{}] frame {}/{} ({})  elapsed {}  ETA {}  {:.1f} Mrays/s", bar, done_,
                                       total_, f.frame, clock_text(elapsed()), clock_text(eta()), f.mrays_per_s);
        // Pad over whatever a longer previous line left.
        std::fprintf(stderr, "%-90s", line.c_str());
        std::fflush(stderr);
        bar_drawn_ = true;
    }
}

void Progress::finish() { interrupt_line(); }

void Progress::interrupt_line() {
    if (bar_drawn_) std::fputc('\n', stderr);
    bar_drawn_ = false;
}

}  // namespace peabody::cli
