#include "render/fault_point.h"

#include <signal.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <iterator>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/suggest.h"

namespace peabody {

namespace {

// The points fault_point is called with (fault_point.h), and what each does.
struct Point {
    std::string_view name;
    bool throws;  // instead of stopping
};
constexpr Point kPoints[] = {
    {"before-frame", false}, {"mid-write", false}, {"before-rename", false}, {"update-throws", true}};

// PEABODY_TEST_STOP_AT's value split at its last colon: the point, and the
// frame as a number when it is one (so "mid-write:03" names frame 3, as a
// frame given anywhere else would).
struct Spec {
    std::string_view point, number;
    std::optional<int> frame;
};

std::optional<Spec> parse_spec(std::string_view text) {
    const size_t colon = text.rfind(':');
    if (colon == std::string_view::npos) return std::nullopt;
    Spec spec{text.substr(0, colon), text.substr(colon + 1), std::nullopt};
    int frame = 0;
    const char* last = spec.number.data() + spec.number.size();
    const auto [end, ec] = std::from_chars(spec.number.data(), last, frame);
    if (ec == std::errc() && end == last) spec.frame = frame;
    return spec;
}

}  // namespace

bool fault_point_armed(const char* point, int frame) {
    const char* text = std::getenv("PEABODY_TEST_STOP_AT");
    if (!text) return false;
    // The numbers compare, not their text: check_fault_points accepts any
    // way of writing the frame, and what it accepts must stop.
    const std::optional<Spec> spec = parse_spec(text);
    return spec && spec->point == point && spec->frame == frame;
}

void fault_point(const char* point, int frame) {
    if (!fault_point_armed(point, frame)) return;
    const std::string want = std::string(point) + ":" + std::to_string(frame);
    // Once: after the stop the variable no longer matches, so a frame's
    // second output (or a resumed frame) runs on.
    ::unsetenv("PEABODY_TEST_STOP_AT");
    const auto it =
        std::find_if(std::begin(kPoints), std::end(kPoints), [&](const Point& p) { return p.name == point; });
    if (it != std::end(kPoints) && it->throws)
        throw std::runtime_error("a test fault at " + want + " (PEABODY_TEST_STOP_AT)");
    ::raise(SIGSTOP);
}

void check_fault_points(std::span<const int> frames) {
    const char* value = std::getenv("PEABODY_TEST_STOP_AT");
    if (!value) return;
    const std::string_view text(value);
    const std::string shown = "PEABODY_TEST_STOP_AT=" + std::string(text);
    const std::optional<Spec> spec = parse_spec(text);
    if (!spec) throw input_error(shown + " is not POINT:FRAME (a test hook: docs/rendering.md, \"Test hooks\")");
    if (std::none_of(std::begin(kPoints), std::end(kPoints), [&](const Point& p) { return p.name == spec->point; })) {
        std::vector<std::string> names;
        for (const Point& p : kPoints) names.emplace_back(p.name);
        throw input_error(shown + ": unknown point '" + std::string(spec->point) + "'; the points are " +
                          and_list(names));
    }
    if (!spec->frame) throw input_error(shown + ": '" + std::string(spec->number) + "' is not a frame number");
    if (std::find(frames.begin(), frames.end(), *spec->frame) == frames.end())
        throw input_error(shown + ": frame " + std::to_string(*spec->frame) +
                          " is not among the frames rendered, so it would never stop");
}

}  // namespace peabody
