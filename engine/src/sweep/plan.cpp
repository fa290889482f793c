// Each point of a sweep: its value as --set gets it, its folder, the scenario its child runs,
// the child's command line, and whether an earlier run of it can stand.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "annulus/coupling/simulation.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/rom/scenario_overrides.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/sweep/sweep.hpp"

namespace annulus::sweep {
namespace {

namespace fs = std::filesystem;

// A value as --set gets it and as a folder name shows it: whole numbers in full (500000, not
// 5e+05), the rest in the shortest form that reads back to the same double.
std::string valueText(double v) {
  if (v == 0) return "0";  // -0 too
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    char b[32];
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
  }
  return formatNumber(v);
}

std::string dirName(std::size_t index, std::size_t count, const std::string& valueText) {
  const std::size_t width = std::max<std::size_t>(2, std::to_string(count).size());
  std::string n = std::to_string(index);
  if (n.size() < width) n.insert(0, width - n.size(), '0');
  std::string v;
  for (char c : valueText)
    v += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' ? c : '_';
  return "point-" + n + "-" + v;
}

std::vector<std::string> childArgv(const SweepFile& f, const SweepSettings& set,
                                   const SweepPoint& p, const std::string& setArg) {
  if (f.mode == SweepMode::Modal)
    return {set.executable, "modal", f.base.string(), "--set", setArg, "--json"};
  return {set.executable,
          "simulate",
          f.base.string(),
          "--set",
          setArg,
          "--out",
          p.dir.string(),
          "--fidelity",
          toString(set.fidelity),
          "--fluid-model",
          toString(set.fluidModel)};
}

// The point's scenario through the loader (hash, wet); its problems into `problems`, a problem of
// the key itself (a fluid key on a dry base) once only.
void checkPointScenario(const Scenario& base, const SweepFile& f, const SweepSettings& set,
                        std::size_t i, SweepPoint& p, ProblemList& problems, bool& keyProblemSeen) {
  const std::string setArg = f.key + "=" + p.valueText;
  try {
    const Scenario s = applyFidelity(
        rom::applyScenarioOverrides(base, {setArg}, false, f.base.string()), set.fidelity);
    p.scenarioHash = scenarioHash(s);
    p.wet = s.fluid.has_value();
  } catch (const InputError& e) {
    for (const auto& pr : e.problems()) {
      if (pr.path.rfind("--set ", 0) == 0) {
        if (!keyProblemSeen)
          problems.add("key", f.key + ": " + pr.message + " (base " + f.base.string() + ")");
        keyProblemSeen = true;
      } else {
        problems.add("values[" + std::to_string(f.valueFields[i]) + "]",
                     setArg + ": " + (pr.path.empty() ? "" : pr.path + ": ") + pr.message);
      }
    }
  }
}

}  // namespace

std::vector<SweepPoint> planSweep(const SweepFile& f, const SweepSettings& set,
                                  ProblemList& problems) {
  Scenario base;
  try {
    base = loadScenarioFile(f.base.string());
  } catch (const InputError& e) {
    for (const auto& p : e.problems())
      problems.add("base (" + f.base.string() + "): " + p.path, p.message);
    return {};
  }
  const fs::path out = set.outDir.value_or("DIR");
  std::vector<SweepPoint> points;
  bool keyProblemSeen = false;
  for (std::size_t i = 0; i < f.values.size(); ++i) {
    SweepPoint p;
    p.index = i + 1;
    p.value = f.values[i];
    p.valueText = valueText(p.value);
    p.dir = out / dirName(p.index, f.values.size(), p.valueText);
    checkPointScenario(base, f, set, i, p, problems, keyProblemSeen);
    p.argv = childArgv(f, set, p, f.key + "=" + p.valueText);
    points.push_back(std::move(p));
  }
  return points;
}

std::string unfinishedReason(const SweepPoint& p, const SweepSettings& set) {
  const fs::path summary = p.dir / "summary.json";
  std::error_code ec;
  if (!fs::exists(summary, ec)) return "no summary.json";
  rom::SummaryIdentity id;
  try {
    std::ifstream in(summary);
    std::stringstream text;
    text << in.rdbuf();
    id = rom::summaryIdentity(text.str(), summary.string());
  } catch (const InputError&) {
  }
  if (id.scenarioHash.empty() || id.fluidModel.empty())
    return "summary.json is not a readable summary (scenario_hash, solver.fluid_model)";
  if (id.scenarioHash != p.scenarioHash)
    return "summary.json is for scenario " + id.scenarioHash + ", not " + p.scenarioHash;
  if (p.wet && isTwoWayFluidModelText(id.fluidModel) != (set.fluidModel == FluidCoupling::TwoWay))
    return "summary.json is of fluid model '" + id.fluidModel + "'";
  return "";
}

std::string commandLine(const std::vector<std::string>& argv) {
  std::string out;
  for (const auto& a : argv) {
    const bool plain = !a.empty() && a.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789_-+=./:,") == std::string::npos;
    out += (out.empty() ? "" : " ") + (plain ? a : "'" + a + "'");
  }
  return out;
}

}  // namespace annulus::sweep
