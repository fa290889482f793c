#pragma once
// The `levels:` block of a calibration config (loadCalibrationConfig):
//   levels:
//     - {name: coarse, backend: coupled:calibration}
//     - {name: fine, backend: coupled:calibration_fine, design: nested, runs: 12}
#include <yaml-cpp/yaml.h>

#include <string>

#include "annulus/core/error.hpp"
#include "annulus/rom/calibrate.hpp"

namespace annulus::rom::detail {

// Fills c.coarseLevelName, c.backend, c.resolutionPreset (from the first entry) and c.levels;
// topLevelBackend: the config also has a top-level `backend:` (then it must equal the first
// level's). Relative cache_dir paths are relative to configPath's folder.
void readLevelsConfig(const YAML::Node& levels, const std::string& configPath, bool topLevelBackend,
                      CalibrationConfig& c, ProblemList& p);

}  // namespace annulus::rom::detail
