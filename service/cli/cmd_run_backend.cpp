// `annulus run-backend --backend NAME SCENARIO --out RESULT.json`: one calibration run through a
// run backend (analytic | structure[:preset] | coupled[:preset]), its figures written as JSON.
// What the Slurm executor submits for each run, so that a run on a cluster node is the same code,
// and gives the same numbers, as a run in `annulus calibrate --executor local`.
#include <iostream>
#include <stdexcept>

#include "annulus/core/error.hpp"
#include "annulus/io/atomic_file.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/scenario/scenario.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO");
  const std::string out = args.require("out");
  const auto backend = rom::makeRunBackend(args.require("backend"));
  const Scenario s = loadScenarioFile(path);
  const rom::RunResult r = backend->run(s);
  try {
    io::writeFileAtomically(out, rom::runResultToJson(r) + "\n");  // a reader sees all or none
  } catch (const std::runtime_error&) {
    throw InputError("--out", "cannot write '" + out + "'");
  }
  std::cout << "wrote " << out << " (" << backend->name() << ", scenario " << scenarioHash(s)
            << ", " << r.wallTime_s << " s)\n";
  return kExitOk;
}

const Registrar reg(
    {"run-backend",
     "annulus run-backend --backend analytic|structure[:preset]|coupled[:preset] SCENARIO "
     "--out RESULT.json",
     "One calibration run through a run backend, its figures (friction and drive torque, "
     "deviation, contact force, SFED, TREE) written as JSON; what `calibrate --executor "
     "slurm` submits for each run.",
     {"out", "backend"},
     {},
     run});

}  // namespace
}  // namespace annulus::cli
