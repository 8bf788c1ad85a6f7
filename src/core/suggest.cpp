#include "core/suggest.h"

#include <algorithm>

#include <fmt/format.h>

namespace peabody {

size_t edit_distance(std::string_view a, std::string_view b) {
    std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string_view closest(std::string_view word, const std::vector<std::string_view>& candidates) {
    std::string_view best;
    size_t best_d = 3;
    for (std::string_view c : candidates) {
        // Long names only: "a" is one edit from "b", which is no hint at all.
        if (c == word) continue;
        size_t d = edit_distance(word, c);
        if (d < best_d && d < word.size()) {
            best_d = d;
            best = c;
        }
    }
    return best;
}

namespace {

std::string joined_list(const std::vector<std::string>& items, std::string_view last_joint) {
    std::string out;
    for (size_t i = 0; i < items.size(); ++i)
        out += (i == 0 ? "" : i + 1 == items.size() ? std::string(last_joint) : std::string(", ")) + items[i];
    return out;
}

}  // namespace

std::string or_list(const std::vector<std::string>& choices) { return joined_list(choices, " or "); }
std::string and_list(const std::vector<std::string>& items) { return joined_list(items, " and "); }

std::string did_you_mean(std::string_view word, const std::vector<std::string_view>& candidates) {
    const std::string_view best = closest(word, candidates);
    return best.empty() ? std::string() : fmt::format(" (did you mean '{}'?)", best);
}

}  // namespace peabody
