#include "annulus/core/did_you_mean.hpp"

#include <algorithm>

namespace annulus {

std::size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);  // one row of the DP table, updated in place
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string closestMatch(std::string_view name, const std::vector<std::string>& candidates,
                         std::size_t* distance) {
  std::string best;
  std::size_t bestD = std::string::npos;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(name, c);
    if (d < bestD) {
      bestD = d;
      best = c;
    }
  }
  if (distance) *distance = bestD;
  return best;
}

}  // namespace annulus
