#pragma once
// One of the study's sweeps (models/scenarios/sweeps/, docs/physics.md sec. 8) run point by point.
// The sweep file names a base scenario, one operating-point key and its values; each point is a
// child process of the `annulus` binary (`simulate BASE --set KEY=V --out DIR/point-NN-V`, or
// `modal BASE --set KEY=V --json`), so a point is exactly the run a user would type and one
// crashing point cannot take the others down. Everything is validated before the first child
// starts; a point whose summary.json is of the same scenario (scenario_hash) and fluid model is
// not run again, so a killed sweep resumes. Writes DIR/sweep.json, DIR/sweep.csv and one SVG per
// quantity against the swept value.
#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "annulus/core/error.hpp"
#include "annulus/coupling/fidelity.hpp"

namespace annulus::sweep {

enum class SweepMode { Simulate, Modal };
const char* toString(SweepMode m);  // simulate | modal

// A sweep file (YAML): name, base, key, values, and optionally mode and study.
struct SweepFile {
  std::string name;
  std::filesystem::path base;  // resolved against the sweep file's folder, as the children get it
  std::string key;             // an operating-point key (annulus/rom/operating_point.hpp)
  std::vector<double> values;  // in the key's unit
  std::vector<std::size_t> valueFields;  // values[i] is the file's values[valueFields[i]]
  SweepMode mode = SweepMode::Simulate;
  std::string study;
  bool pointsCheckable = false;  // base and key are good: each point's scenario can be checked
};

// Every problem of the file into `problems`, with its key path (a file that cannot be read or is
// no YAML mapping throws InputError at once).
SweepFile loadSweepFile(const std::string& path, ProblemList& problems);

// How the children run; fidelity and fluid model apply to simulate sweeps.
struct SweepSettings {
  std::optional<std::filesystem::path> outDir;  // absent: plan only (--list)
  Fidelity fidelity = Fidelity::AsGiven;
  FluidCoupling fluidModel = FluidCoupling::TwoWay;
  int jobs = 1;            // children at a time; each gets one OpenMP thread when > 1
  std::string executable;  // the annulus binary the children run
};

// One point: the scenario its child runs, and what became of it.
struct SweepPoint {
  std::size_t index = 0;  // 1-based, in the sweep file's order
  double value = 0.0;
  std::string valueText;  // what --set gets (reads back to `value`)
  std::filesystem::path dir;
  std::string scenarioHash;  // of the scenario as the child runs it (override and fidelity applied)
  bool wet = false;
  std::vector<std::string> argv;
  std::string status = "to run";  // to run | ok | resumed | failed
  std::string error;
  double wall_s = 0.0;
  std::vector<std::pair<std::string, double>> results;  // column (with its unit) -> value
  std::vector<std::string> modeKinds;                   // modal sweeps: the kind of each mode
};

// Every point's scenario, checked up front: an override out of the scenario's range is reported
// (for all points at once, beside the file's own problems) before any child runs.
std::vector<SweepPoint> planSweep(const SweepFile& f, const SweepSettings& set,
                                  ProblemList& problems);

// Why a simulate point must run: "" when its folder holds a summary.json of the same scenario
// and fluid model (it resumes), else the reason.
std::string unfinishedReason(const SweepPoint& p, const SweepSettings& set);

// Runs the points not finished, `set.jobs` at a time; progress lines (with ETA) to `progress`.
void runSweep(std::vector<SweepPoint>& points, const SweepFile& f, const SweepSettings& set,
              std::ostream& progress);

// sweep.json, sweep.csv and one SVG per quantity in set.outDir.
void writeSweepOutputs(const std::vector<SweepPoint>& points, const SweepFile& f,
                       const SweepSettings& set, double wall_s);

std::size_t countStatus(const std::vector<SweepPoint>& points, const std::string& status);

// argv as one line a shell would read back (plain words bare, the rest single-quoted).
std::string commandLine(const std::vector<std::string>& argv);

}  // namespace annulus::sweep
