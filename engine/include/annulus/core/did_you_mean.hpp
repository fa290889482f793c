#pragma once
// The did-you-mean suggestion of every loader and flag parser: the known name nearest to a
// misspelt one by edit distance.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace annulus {

// Levenshtein distance: the fewest single-character insertions, deletions and substitutions.
std::size_t editDistance(std::string_view a, std::string_view b);

// The candidate nearest to `name` (the first of equally near ones); "" when there is none.
// `distance`, when given, receives its edit distance.
std::string closestMatch(std::string_view name, const std::vector<std::string>& candidates,
                         std::size_t* distance = nullptr);

}  // namespace annulus
