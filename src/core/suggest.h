// "Did you mean" hints for misspelt names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace peabody {

// Levenshtein distance between two words.
size_t edit_distance(std::string_view a, std::string_view b);

// " (did you mean 'x'?)" for the candidate closest to `word` within two
// edits (and closer than the word's own length), or "" when none is.
std::string did_you_mean(std::string_view word, const std::vector<std::string_view>& candidates);

}  // namespace peabody
