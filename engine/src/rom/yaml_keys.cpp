#include "yaml_keys.hpp"

#include <algorithm>
#include <numeric>

namespace annulus::rom::detail {

std::string didYouMean(const std::string& key, const std::vector<std::string>& known) {
  std::string best;
  std::size_t bestD = std::string::npos;
  for (const auto& k : known) {
    // Edit distance, small strings.
    std::vector<std::size_t> row(k.size() + 1);
    std::iota(row.begin(), row.end(), std::size_t{0});
    for (std::size_t i = 1; i <= key.size(); ++i) {
      std::size_t diag = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= k.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (key[i - 1] == k[j - 1] ? 0u : 1u)});
        diag = up;
      }
    }
    if (row[k.size()] < bestD) {
      bestD = row[k.size()];
      best = k;
    }
  }
  return best;
}

void checkKeys(const YAML::Node& n, const std::string& path, const std::vector<std::string>& known,
               ProblemList& p) {
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(known.begin(), known.end(), k) == known.end())
      p.add(path.empty() ? k : path + "." + k,
            "unknown key; did you mean '" + didYouMean(k, known) + "'?");
  }
}

}  // namespace annulus::rom::detail
