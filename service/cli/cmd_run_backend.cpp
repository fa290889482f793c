// `annulus run-backend --backend NAME SCENARIO --out RESULT.json`: one calibration run through a
// run backend (analytic | structure[:preset] | coupled[:preset]), its figures written as JSON.
// What the Slurm executor submits for each run, so that a run on a cluster node is the same code,
// and gives the same numbers, as a run in `annulus calibrate --executor local`.
// Started by an MPI launcher (srun --mpi=pmix, mpirun) with K processes, the ranks share the
// coupled backend's fluid strips as `annulus simulate` does (strip k on rank k mod K) and give
// one process's figures; rank 0 writes the result, with "mpi_ranks": K beside the figures.
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "annulus/core/error.hpp"
#include "annulus/coupling/simulation.hpp"
#include "annulus/coupling/strip_comm.hpp"
#include "annulus/io/atomic_file.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/scenario/scenario.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO");
  const std::string out = args.require("out");
  const std::string backendName = args.require("backend");
  (void)rom::makeRunBackend(backendName);  // a bad name is reported before MPI starts
  const Scenario s = loadScenarioFile(path);
  std::shared_ptr<coupling::StripComm> comm;
  if (const int launched = coupling::mpiLaunchSize(); launched > 0) {
    if (coupling::mpiAvailable())
      comm = coupling::initMpiStripComm();
    else if (launched > 1)
      throw std::runtime_error("started by an MPI launcher as one of " + std::to_string(launched) +
                               " processes, but this annulus was built without MPI; rebuild "
                               "with MPI installed or run one task");
  }
  const bool root = !comm || comm->rank() == 0;
  const int ranks = comm ? comm->size() : 1;
  const auto backend = rom::makeRunBackend(backendName, comm);
  if (root && ranks > 1) {
    const bool coupled = backendName.rfind("coupled", 0) == 0;
    const auto colon = backendName.find(':');
    const auto preset = fidelityFromString(
        colon == std::string::npos ? "calibration" : backendName.substr(colon + 1));
    if (coupled && preset && s.fluid)
      std::cerr << "annulus run-backend: " << ranks << " MPI ranks share "
                << applyFidelity(s, *preset).fluid->strips
                << " fluid strips (strip k on rank k mod " << ranks << ")\n";
    else
      std::cerr << "annulus run-backend: " << ranks << " MPI ranks each run the whole "
                << backend->name() << " run (no fluid strips to share)\n";
  }
  rom::RunResult r;
  try {
    r = backend->run(s);
  } catch (const coupling::StripFailure& e) {
    if (e.local() || root) std::cerr << "error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    if (ranks > 1) {  // seen by this rank alone: the others would wait for it
      std::cerr << "error (MPI rank " << comm->rank() << "): " << e.what() << "\n";
      comm->abort(kExitFailure);
    }
    throw;
  }
  if (!root) return kExitOk;
  nlohmann::json result = nlohmann::json::parse(rom::runResultToJson(r));
  result["mpi_ranks"] = ranks;
  try {
    io::writeFileAtomically(out, result.dump(2) + "\n");  // a reader sees all or none
  } catch (const std::runtime_error&) {
    throw InputError("--out", "cannot write '" + out + "'");
  }
  std::cout << "wrote " << out << " (" << backend->name() << ", scenario " << scenarioHash(s)
            << ", " << r.wallTime_s << " s"
            << (ranks > 1 ? ", " + std::to_string(ranks) + " MPI ranks" : "") << ")\n";
  return kExitOk;
}

const Registrar reg(
    {"run-backend",
     "annulus run-backend --backend analytic|structure[:preset]|coupled[:preset] SCENARIO "
     "--out RESULT.json",
     "One calibration run through a run backend, its figures (friction and drive torque, "
     "deviation, contact force, SFED, TREE) written as JSON; what `calibrate --executor "
     "slurm` submits for each run. Under srun or mpirun with K processes the coupled "
     "backend's ranks share the fluid strips (the same figures as one process).",
     {"out", "backend"},
     {},
     run});

}  // namespace
}  // namespace annulus::cli
