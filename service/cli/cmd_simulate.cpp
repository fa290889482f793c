// `annulus simulate SCENARIO.yaml --out DIR`: a full run (docs/interfaces.md): the drill-string
// dynamics, two-way coupled to MPS annulus strips when the scenario has a fluid block. Writes
// summary.json, timeseries.csv, contact_profile.csv, SVG plots and (--vtk) VTU strip snapshots;
// progress with ETA on stderr. The run itself lives in the engine (annulus/coupling/simulation.hpp)
// so that recomputation jobs and calibration run exactly the same thing.
// Started by mpirun (OpenMPI) with several processes, the ranks share the fluid strips
// (annulus/coupling/strip_comm.hpp): rank 0 writes the files and prints; a serial run never
// calls MPI.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "annulus/core/error.hpp"
#include "annulus/coupling/simulation.hpp"
#include "annulus/coupling/strip_comm.hpp"
#include "annulus/run/checkpoint.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

const std::vector<std::string> kValueFlags{
    "out",           "fidelity", "fluid-model",           "coupling-tolerance",
    "coupling-step", "set",      "checkpoint-interval-s", "checkpoint-wall-s",
    "resume"};
const std::vector<std::string> kBoolFlags{"vtk", "json", "dry"};

// A checkpointed run records its command line in DIR/checkpoint/run.json (the scenario path made
// absolute), so that `--resume DIR` runs the same command again, from the checkpoint.
void recordCommandLine(const Args& args, const std::vector<std::string>& argv,
                       const std::string& outDir) {
  nlohmann::json j;
  std::vector<std::string> stored = argv;
  const std::string path = args.positional(0, "SCENARIO.yaml");
  for (std::string& a : stored)
    if (a == path) a = std::filesystem::absolute(path).string();
  j["args"] = stored;
  const std::filesystem::path dir = run::checkpointDirectory(outDir);
  std::filesystem::create_directories(dir);
  std::ofstream((dir / "run.json").string()) << j.dump(2) << "\n";
}

std::vector<std::string> recordedCommandLine(const std::string& dir) {
  const std::filesystem::path file = run::checkpointDirectory(dir) / "run.json";
  std::ifstream in(file);
  if (!in)
    throw InputError("--resume",
                     "'" + dir + "' holds no checkpointed run (" + file.string() + " is missing)");
  try {
    return nlohmann::json::parse(in).at("args").get<std::vector<std::string>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError("--resume", file.string() + " is unreadable: " + e.what());
  }
}

int runWith(const Args& args, const std::vector<std::string>& argv, bool resume) {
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
  if (auto c = args.number("checkpoint-interval-s", 1e-9, 1e9)) o.checkpointInterval_s = *c;
  if (auto c = args.number("checkpoint-wall-s", 1e-3, 1e9)) o.checkpointWall_s = *c;
  o.resume = resume;
  if (s.fluid && o.coupling == FluidCoupling::AddedMassOnly)
    std::cerr
        << "annulus simulate: fluid as buoyancy and added mass only (--fluid-model added-mass): "
           "no film forces, no viscous torque\n";
  // MPI only after the input is known good (a bad scenario is reported like a serial run's).
  std::shared_ptr<coupling::StripComm> comm;
  if (const int launched = coupling::mpiLaunchSize(); launched > 0) {
    if (coupling::mpiAvailable())
      comm = coupling::initMpiStripComm();
    else if (launched > 1)
      throw std::runtime_error(
          "started by an MPI launcher as one of " + std::to_string(launched) +
          " processes, but this annulus was built without MPI (every process would "
          "run the whole job and write the same files); rebuild with MPI installed");
  }
  const bool root = !comm || comm->rank() == 0;
  const bool parallel = comm && comm->size() > 1;
  const std::string who = parallel ? " (MPI rank " + std::to_string(comm->rank()) + " of " +
                                         std::to_string(comm->size()) + ")"
                                   : "";
  o.couplingOptions.comm = comm;
  o.progressToStderr = root;
  if (root && !resume && (o.checkpointInterval_s > 0 || o.checkpointWall_s > 0))
    recordCommandLine(args, argv, outDir);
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
    std::cout << "wrote " << outDir << "/summary.json: friction torque "
              << summary["friction_torque_Nm"]["mean"] << " N m, drive torque "
              << summary["drive_torque_Nm"]["mean"] << " N m, deviation "
              << summary["deviation_angle_deg"]["mean"]
              << " deg (fluid model: " << summary["solver"]["fluid_model"] << ")\n";
  }
  return kExitOk;
}

int run(const Args& args) {
  const std::optional<std::string> resumeDir = args.value("resume");
  if (!resumeDir) return runWith(args, args.original(), false);
  if (!args.positionals().empty() || args.has("out"))
    throw InputError(
        "--resume", "takes the run's directory alone (its command line is in checkpoint/run.json)");
  std::vector<std::string> argv = recordedCommandLine(*resumeDir);
  // The recorded line, its output directory replaced by the one given (the folder may have moved).
  for (std::size_t i = 0; i + 1 < argv.size(); ++i)
    if (argv[i] == "--out") argv[i + 1] = *resumeDir;
  for (std::string& a : argv)
    if (a.rfind("--out=", 0) == 0) a = "--out=" + *resumeDir;
  if (args.has("json")) argv.push_back("--json");
  const Args recorded(argv, kValueFlags, kBoolFlags);
  return runWith(recorded, argv, true);
}

const Registrar reg(
    {"simulate",
     "annulus simulate SCENARIO.yaml --out DIR [--vtk] [--json] [--fidelity as_given|calibration|"
     "standard|fine] [--fluid-model two-way|added-mass] [--coupling-tolerance X] [--coupling-step "
     "SECONDS] "
     "[--set KEY=VALUE ...] [--dry] [--checkpoint-interval-s S] [--checkpoint-wall-s W] | "
     "annulus simulate --resume DIR [--json]",
     "Full run: drill-string dynamics with Hertz contact and friction, two-way coupled to MPS "
     "annulus strips when the scenario has a fluid block. Writes summary.json, timeseries.csv, "
     "contact_profile.csv, SVG plots (torques, orbit, contact force, deviation angle, strip "
     "velocity/pressure) and, with --vtk, VTU snapshots of the strips for ParaView. "
     "--checkpoint-interval-s S / --checkpoint-wall-s W: a checkpoint into DIR/checkpoint/ every S "
     "of simulated or W of wall time (the last two kept); --resume DIR continues the run from its "
     "newest valid checkpoint, bit for bit (docs/checkpoints.md).",
     kValueFlags, kBoolFlags, run});

}  // namespace
}  // namespace annulus::cli
