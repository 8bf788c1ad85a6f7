#include "render/output_names.h"

#include <cctype>

#include <fmt/format.h>

namespace peabody {

namespace {

// The first frame field: [start, end) and its width; false when none.
bool find_field(const std::string& p, size_t& start, size_t& end, int& width) {
    for (size_t i = 0; i < p.size(); ++i) {
        if (p[i] == '#') {
            size_t j = i;
            while (j < p.size() && p[j] == '#') ++j;
            start = i;
            end = j;
            width = static_cast<int>(j - i);
            return true;
        }
        if (p[i] == '%') {
            size_t j = i + 1;
            int w = 0;
            while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j]))) w = w * 10 + (p[j++] - '0');
            if (j < p.size() && p[j] == 'd' && w <= 32) {
                start = i;
                end = j + 1;
                width = w;
                return true;
            }
        }
    }
    return false;
}

}  // namespace

bool has_frame_field(const std::string& pattern) {
    size_t start, end;
    int width;
    return find_field(pattern, start, end, width);
}

std::string expand_frame_pattern(const std::string& pattern, int frame) {
    size_t start, end;
    int width;
    if (!find_field(pattern, start, end, width)) return pattern;
    const std::string number = frame < 0 ? "-" + fmt::format("{:0{}}", -static_cast<long>(frame), width)
                                         : fmt::format("{:0{}}", frame, width);
    return pattern.substr(0, start) + number + pattern.substr(end);
}

}  // namespace peabody
