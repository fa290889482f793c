// `annulus sweep SWEEP.yaml --out DIR [--jobs N] [--fidelity ..] [--fluid-model ..] [--list]`: one
// of the study's sweeps run point by point (annulus/sweep/sweep.hpp); this file parses the flags
// and prints.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "annulus/core/error.hpp"
#include "annulus/core/process.hpp"
#include "annulus/sweep/sweep.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

namespace fs = std::filesystem;

int listPoints(const std::vector<sweep::SweepPoint>& points, const sweep::SweepFile& f,
               const sweep::SweepSettings& set) {
  std::cout << "sweep " << f.name << ": " << f.key << " at " << points.size() << " points, mode "
            << toString(f.mode) << ", base " << f.base.string() << "\n";
  if (!f.study.empty()) std::cout << "study: " << f.study << "\n";
  for (const sweep::SweepPoint& p : points) {
    std::string state = "to run";
    if (f.mode == sweep::SweepMode::Simulate && set.outDir &&
        sweep::unfinishedReason(p, set).empty())
      state = "done (resumable)";
    std::cout << "  " << p.dir.filename().string() << "  " << f.key << "=" << p.valueText << "  ["
              << state << "]  " << sweep::commandLine(p.argv) << "\n";
  }
  return kExitOk;
}

int run(const Args& args) {
  const std::string path = args.positional(0, "SWEEP.yaml");
  if (args.positionals().size() > 1)
    throw InputError(args.positionals()[1],
                     "unexpected argument; usage: annulus sweep SWEEP.yaml --out DIR ...");
  sweep::SweepSettings set;
  if (const auto out = args.value("out")) set.outDir = *out;
  set.fidelity = fidelityFlag(args);
  set.fluidModel = fluidModelFlag(args);
  set.jobs = parseJobs(args);
  set.executable = process::selfExecutable();
  ProblemList problems;
  const sweep::SweepFile f = sweep::loadSweepFile(path, problems);
  if (f.mode == sweep::SweepMode::Modal && (args.has("fidelity") || args.has("fluid-model")))
    problems.add(args.has("fidelity") ? "--fidelity" : "--fluid-model",
                 "applies to simulate sweeps; '" + path + "' is a modal sweep (mode: modal)");
  std::vector<sweep::SweepPoint> points;
  if (f.pointsCheckable && !f.values.empty()) points = sweep::planSweep(f, set, problems);
  if (!set.outDir && !args.has("list"))
    problems.add("--out", "required flag is missing (the sweep's folder; or --list to plan only)");
  problems.throwIfAny();
  if (args.has("list")) return listPoints(points, f, set);
  fs::create_directories(*set.outDir);
  const auto t0 = std::chrono::steady_clock::now();
  sweep::runSweep(points, f, set, std::cerr);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sweep::writeSweepOutputs(points, f, set, wall);
  const std::size_t failed = sweep::countStatus(points, "failed");
  const std::size_t resumed = sweep::countStatus(points, "resumed");
  std::printf(
      "wrote %s, sweep.csv and plots: %zu points (%zu run, %zu done earlier, %zu failed) in %.1f "
      "s\n",
      (*set.outDir / "sweep.json").string().c_str(), points.size(),
      points.size() - failed - resumed, resumed, failed, wall);
  return failed ? kExitFailure : kExitOk;
}

const Registrar reg(
    {"sweep",
     "annulus sweep SWEEP.yaml --out DIR [--jobs N] [--fidelity "
     "as_given|calibration|standard|fine] "
     "[--fluid-model two-way|added-mass] [--list]",
     "Runs one sweep file (models/scenarios/sweeps/: a base scenario, an operating-point key and "
     "its values) as one `annulus simulate` (or `annulus modal`) child per point, --jobs at a "
     "time; resumes points whose summary.json matches; writes sweep.json, sweep.csv and an SVG "
     "per quantity against the swept value. --list prints the points and their commands only.",
     {"out", "jobs", "fidelity", "fluid-model"},
     {"list"},
     run});

}  // namespace
}  // namespace annulus::cli
