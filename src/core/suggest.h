// "Did you mean" hints for misspelt names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace peabody {

// Levenshtein distance between two words.
size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word` within two edits (and closer than the
// word's own length), or "" when none is: the one did_you_mean names.
std::string_view closest(std::string_view word, const std::vector<std::string_view>& candidates);

// " (did you mean 'x'?)" for the candidate closest to `word` within two
// edits (and closer than the word's own length), or "" when none is.
std::string did_you_mean(std::string_view word, const std::vector<std::string_view>& candidates);

// The choices as a sentence lists them: "a", "a or b", "a, b or c".
std::string or_list(const std::vector<std::string>& choices);
// The same with "and": "a, b and c".
std::string and_list(const std::vector<std::string>& items);

// did_you_mean among the names of a list of constructs (anything with `name`).
template <typename List>
std::string did_you_mean_name(std::string_view word, const List& list) {
    std::vector<std::string_view> names;
    for (const auto& item : list) names.push_back(item.name);
    return did_you_mean(word, names);
}

}  // namespace peabody
