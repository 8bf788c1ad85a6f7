#include "render/fault_point.h"

#include <signal.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <iterator>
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

}  // namespace

bool fault_point_armed(const char* point, int frame) {
    const char* spec = std::getenv("PEABODY_TEST_STOP_AT");
    return spec && std::string(point) + ":" + std::to_string(frame) == spec;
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
    const char* spec = std::getenv("PEABODY_TEST_STOP_AT");
    if (!spec) return;
    const std::string_view text(spec);
    const std::string shown = "PEABODY_TEST_STOP_AT=" + std::string(text);
    const size_t colon = text.rfind(':');
    if (colon == std::string_view::npos)
        throw input_error(shown + " is not POINT:FRAME (a test hook: docs/rendering.md, \"Test hooks\")");
    const std::string_view point = text.substr(0, colon), number = text.substr(colon + 1);
    if (std::none_of(std::begin(kPoints), std::end(kPoints), [&](const Point& p) { return p.name == point; })) {
        std::vector<std::string> names;
        for (const Point& p : kPoints) names.emplace_back(p.name);
        throw input_error(shown + ": unknown point '" + std::string(point) + "'; the points are " + and_list(names));
    }
    int frame = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), frame);
    if (ec != std::errc() || end != number.data() + number.size())
        throw input_error(shown + ": '" + std::string(number) + "' is not a frame number");
    if (std::find(frames.begin(), frames.end(), frame) == frames.end())
        throw input_error(shown + ": frame " + std::to_string(frame) +
                          " is not among the frames rendered, so it would never stop");
}

}  // namespace peabody
