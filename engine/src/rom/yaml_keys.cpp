#include "yaml_keys.hpp"

#include <algorithm>

#include "annulus/core/did_you_mean.hpp"

namespace annulus::rom::detail {

void checkKeys(const YAML::Node& n, const std::string& path, const std::vector<std::string>& known,
               ProblemList& p) {
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(known.begin(), known.end(), k) == known.end())
      p.add(path.empty() ? k : path + "." + k,
            "unknown key; did you mean '" + closestMatch(k, known) + "'?");
  }
}

}  // namespace annulus::rom::detail
