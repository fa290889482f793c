#pragma once
// Unknown-key checks of the YAML configs (calibration, its levels): an unknown key is an error
// that names the closest known one.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "annulus/core/error.hpp"

namespace annulus::rom::detail {

// Adds "unknown key; did you mean ..." to p for every key of map n not in known.
void checkKeys(const YAML::Node& n, const std::string& path, const std::vector<std::string>& known,
               ProblemList& p);

}  // namespace annulus::rom::detail
