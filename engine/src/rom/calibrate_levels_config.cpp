#include "calibrate_levels_config.hpp"

#include <cmath>
#include <filesystem>

#include "yaml_keys.hpp"

namespace annulus::rom::detail {
namespace {

std::string text(const YAML::Node& n, const char* key, const std::string& def) {
  return n[key] ? n[key].as<std::string>() : def;
}

// The fidelity preset a backend name carries ("coupled:calibration" -> "calibration").
std::string presetOf(const std::string& backend) {
  const auto colon = backend.find(':');
  return colon == std::string::npos ? backend : backend.substr(colon + 1);
}

int integer(const YAML::Node& n, const std::string& path, int lo, int hi, int def, ProblemList& p) {
  if (!n) return def;
  try {
    const double v = n.as<double>();
    if (v == std::floor(v) && v >= lo && v <= hi) return static_cast<int>(v);
  } catch (const YAML::Exception&) {
  }
  std::string message = "'";  // built by appends: GCC 12 warns falsely on "'" + std::string&&
  message += n.as<std::string>("?");
  message += "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  p.add(path, message);
  return def;
}

FidelityLevelConfig fineLevel(const YAML::Node& n, const std::string& path,
                              const std::string& configPath, const CalibrationConfig& c,
                              ProblemList& p) {
  checkKeys(n, path,
            {"name", "backend", "preset", "solver_label", "design", "runs", "seed", "cache_dir"},
            p);
  FidelityLevelConfig f;
  f.name = text(n, "name", "");
  f.backend = text(n, "backend", "");
  if (f.backend.empty()) p.add(path + ".backend", "missing (the run backend of this level)");
  f.preset = text(n, "preset", presetOf(f.backend));
  f.solverLabel = text(n, "solver_label", "");
  f.design = text(n, "design", f.design);
  if (f.design != "nested") p.add(path + ".design", "'" + f.design + "'; allowed: nested");
  // At least 3: the fine level's fit needs 3 finished runs (calibrateLevels).
  f.runs = integer(n["runs"], path + ".runs", 3, 100000, 0, p);
  if (!n["runs"])
    p.add(path + ".runs", "missing (how many of the coarse runs to repeat at this level)");
  f.seed = static_cast<std::uint64_t>(
      integer(n["seed"], path + ".seed", 0, 2000000000, static_cast<int>(c.seed), p));
  f.cacheDir = text(n, "cache_dir", "");
  if (!f.cacheDir.empty() && std::filesystem::path(f.cacheDir).is_relative())
    f.cacheDir = (std::filesystem::path(configPath).parent_path() / f.cacheDir).string();
  return f;
}

}  // namespace

void readLevelsConfig(const YAML::Node& levels, const std::string& configPath, bool topLevelBackend,
                      CalibrationConfig& c, ProblemList& p) {
  if (!levels.IsSequence() || levels.size() != 2) {
    p.add("levels",
          "must be a list of 2 levels, coarse first ({name, backend} each; the second "
          "with design: nested and runs: N)");
    return;
  }
  const YAML::Node coarse = levels[0];
  checkKeys(coarse, "levels[0]", {"name", "backend", "preset", "solver_label"}, p);
  c.coarseLevelName = text(coarse, "name", "");
  const std::string backend = text(coarse, "backend", "");
  if (backend.empty())
    p.add("levels[0].backend", "missing (the run backend of the coarse level)");
  else if (topLevelBackend && backend != c.backend)
    p.add("backend", "'" + c.backend + "' differs from levels[0].backend '" + backend +
                         "' (give the backend once, in levels)");
  else
    c.backend = backend;
  c.resolutionPreset = text(
      coarse, "preset", c.resolutionPreset == "default" ? presetOf(backend) : c.resolutionPreset);
  c.solverLabel = text(coarse, "solver_label", c.solverLabel);
  std::vector<std::string> names = {c.coarseLevelName};
  for (std::size_t i = 1; i < levels.size(); ++i) {
    const std::string path = "levels[" + std::to_string(i) + "]";
    FidelityLevelConfig f = fineLevel(levels[i], path, configPath, c, p);
    for (const auto& n : names)
      if (n == f.name) p.add(path + ".name", "'" + f.name + "' is not unique");
    names.push_back(f.name);
    c.levels.push_back(std::move(f));
  }
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i].empty()) p.add("levels[" + std::to_string(i) + "].name", "missing");
}

}  // namespace annulus::rom::detail
