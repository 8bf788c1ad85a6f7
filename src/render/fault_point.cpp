#include "render/fault_point.h"

#include <signal.h>

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <string>
#include <string_view>

namespace peabody {

void fault_point(const char* point, int frame) {
    const char* spec = std::getenv("PEABODY_TEST_STOP_AT");
    if (!spec) return;
    const std::string want = std::string(point) + ":" + std::to_string(frame);
    if (want != spec) return;
    // Once: after the stop the variable no longer matches, so a frame's
    // second output (or a resumed frame) runs on.
    ::unsetenv("PEABODY_TEST_STOP_AT");
    ::raise(SIGSTOP);
}

std::string fault_point_problem(std::span<const int> frames) {
    const char* spec = std::getenv("PEABODY_TEST_STOP_AT");
    if (!spec) return {};
    const std::string_view text(spec);
    const std::string shown = "PEABODY_TEST_STOP_AT=" + std::string(text);
    const size_t colon = text.rfind(':');
    if (colon == std::string_view::npos)
        return shown + " is not POINT:FRAME (a test hook: docs/rendering.md, \"Test hooks\")";
    const std::string_view point = text.substr(0, colon), number = text.substr(colon + 1);
    // The points fault_point is called with (fault_point.h).
    constexpr std::string_view kPoints[] = {"before-frame", "mid-write", "before-rename"};
    if (std::find(std::begin(kPoints), std::end(kPoints), point) == std::end(kPoints))
        return shown + ": unknown point '" + std::string(point) + "'; the points are " + std::string(kPoints[0]) +
               ", " + std::string(kPoints[1]) + " and " + std::string(kPoints[2]);
    int frame = 0;
    const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), frame);
    if (ec != std::errc() || end != number.data() + number.size())
        return shown + ": '" + std::string(number) + "' is not a frame number";
    if (std::find(frames.begin(), frames.end(), frame) == frames.end())
        return shown + ": frame " + std::to_string(frame) + " is not among the frames rendered, so it would never stop";
    return {};
}

}  // namespace peabody
