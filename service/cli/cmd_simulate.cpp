// `annulus simulate SCENARIO.yaml --out DIR`: a full run (CONTRACTS.md): the drill-string
// dynamics, two-way coupled to MPS annulus strips when the scenario has a fluid block. Writes
// summary.json, timeseries.csv, contact_profile.csv, SVG plots and (--vtk) VTU strip snapshots;
// progress with ETA on stderr. The run itself lives in the engine (annulus/coupling/simulation.hpp)
// so that recomputation jobs and calibration run exactly the same thing.
// Started by mpirun (OpenMPI) with several processes, the ranks share the fluid strips
// (annulus/coupling/strip_comm.hpp): rank 0 writes the files and prints; a serial run never
// calls MPI.
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <nlohmann/json.hpp>

#include "annulus/coupling/simulation.hpp"
#include "annulus/coupling/strip_comm.hpp"
#include "annulus/core/error.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO.yaml");
  const std::string outDir = args.require("out");
  Scenario s = applyScenarioOverrides(loadScenarioFile(path), args, path);
  s = applyFidelity(s, fidelityFlag(args));
  SimulationOptions o;
  o.outDir = outDir;
  o.vtk = args.has("vtk");
  o.progressToStderr = true;
  o.coupling = fluidModelFlag(args);
  if (auto t = args.number("coupling-tolerance", 1e-8, 0.5)) o.couplingOptions.tolerance = *t;
  // The coupling step (s); the default is the structure's nominal step, at most 5e-4 s.
  if (auto h = args.number("coupling-step", 1e-6, 5e-3)) o.couplingOptions.couplingStep_s = *h;
  if (s.fluid && o.coupling == FluidCoupling::AddedMassOnly)
    std::cerr << "annulus simulate: fluid as buoyancy and added mass only (--fluid-model added-mass): "
                 "no film forces, no viscous torque\n";
  // MPI only after the input is known good (a bad scenario is reported like a serial run's).
  std::shared_ptr<coupling::StripComm> comm;
  if (const int launched = coupling::mpiLaunchSize(); launched > 0) {
    if (coupling::mpiAvailable())
      comm = coupling::initMpiStripComm();
    else if (launched > 1)
      throw std::runtime_error("started by an MPI launcher as one of " + std::to_string(launched) +
                               " processes, but this annulus was built without MPI (every process would "
                               "run the whole job and write the same files); rebuild with MPI installed");
  }
  const bool root = !comm || comm->rank() == 0;
  const bool parallel = comm && comm->size() > 1;
  const std::string who =
      parallel ? " (MPI rank " + std::to_string(comm->rank()) + " of " + std::to_string(comm->size()) + ")" : "";
  o.couplingOptions.comm = comm;
  o.progressToStderr = root;
  if (parallel && root && s.fluid && o.coupling == FluidCoupling::TwoWay) {
    std::cerr << "annulus simulate: " << comm->size() << " MPI ranks share " << s.fluid->strips
              << " fluid strips (strip k on rank k mod " << comm->size() << ")\n";
    if (s.fluid->strips < comm->size())
      std::cerr << "annulus simulate: more ranks than strips: " << comm->size() - s.fluid->strips
                << " rank(s) step no strip\n";
  }
  nlohmann::json summary;
  try {
    summary = nlohmann::json::parse(runSimulation(s, o));
  } catch (const coupling::StripFailure& e) {
    // Every rank threw this at the same point: the owner reports it and all end normally.
    if (e.local() || root) std::cerr << "error" << who << ": " << e.what() << "\n";
    return kExitFailure;  // the communicator goes out of scope: MPI_Finalize on every rank
  } catch (const std::exception& e) {
    // Seen by this rank alone (a file rank 0 could not write, ...): the others would wait for it
    // in their next collective, so the whole run ends here.
    if (parallel) {
      std::cerr << "error" << who << ": " << e.what() << "\n";
      comm->abort(kExitFailure);
    }
    throw;
  }
  if (!root) return kExitOk;
  if (args.has("json")) {
    std::cout << summary.dump(2) << "\n";
  } else {
    std::cout << "wrote " << outDir << "/summary.json: friction torque " << summary["friction_torque_Nm"]["mean"]
              << " N m, drive torque " << summary["drive_torque_Nm"]["mean"] << " N m, deviation "
              << summary["deviation_angle_deg"]["mean"] << " deg (fluid model: " << summary["solver"]["fluid_model"]
              << ")\n";
  }
  return kExitOk;
}

const Registrar reg({"simulate",
                     "annulus simulate SCENARIO.yaml --out DIR [--vtk] [--json] [--fidelity as_given|calibration|"
                     "standard|fine] [--fluid-model two-way|added-mass] [--coupling-tolerance X] [--coupling-step SECONDS] [--set KEY=VALUE ...] [--dry]",
                     "Full run: drill-string dynamics with Hertz contact and friction, two-way coupled to MPS "
                     "annulus strips when the scenario has a fluid block. Writes summary.json, timeseries.csv, "
                     "contact_profile.csv, SVG plots (torques, orbit, contact force, deviation angle, strip "
                     "velocity/pressure) and, with --vtk, VTU snapshots of the strips for ParaView.",
                     {"out", "fidelity", "fluid-model", "coupling-tolerance", "coupling-step", "set"},
                     {"vtk", "json", "dry"},
                     run});

}  // namespace
}  // namespace annulus::cli
