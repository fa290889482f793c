// `annulus simulate SCENARIO.yaml --out DIR`: a full run (CONTRACTS.md): the drill-string
// dynamics, two-way coupled to MPS annulus strips when the scenario has a fluid block. Writes
// summary.json, timeseries.csv, contact_profile.csv, SVG plots and (--vtk) VTU strip snapshots;
// progress with ETA on stderr. The run itself lives in the engine (annulus/coupling/simulation.hpp)
// so that recomputation jobs and calibration run exactly the same thing.
#include <iostream>
#include <nlohmann/json.hpp>

#include "annulus/coupling/simulation.hpp"
#include "annulus/core/error.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

Fidelity parseFidelity(const std::string& v) {
  if (v == "as_given") return Fidelity::AsGiven;
  if (v == "calibration") return Fidelity::Calibration;
  if (v == "standard") return Fidelity::Standard;
  if (v == "fine") return Fidelity::Fine;
  throw InputError("--fidelity", "'" + v + "' is not one of as_given | calibration | standard | fine");
}

int run(const Args& args) {
  const std::string path = args.positional(0, "SCENARIO.yaml");
  const std::string outDir = args.require("out");
  Scenario s = applyScenarioOverrides(loadScenarioFile(path), args, path);
  s = applyFidelity(s, parseFidelity(args.value("fidelity").value_or("as_given")));
  SimulationOptions o;
  o.outDir = outDir;
  o.vtk = args.has("vtk");
  o.progressToStderr = true;
  const std::string fm = args.value("fluid-model").value_or("two-way");
  if (fm == "two-way")
    o.coupling = FluidCoupling::TwoWay;
  else if (fm == "added-mass")
    o.coupling = FluidCoupling::AddedMassOnly;
  else
    throw InputError("--fluid-model", "'" + fm + "' is not one of two-way | added-mass");
  if (auto t = args.value("coupling-tolerance")) {
    try {
      o.couplingOptions.tolerance = std::stod(*t);
    } catch (...) {
      throw InputError("--coupling-tolerance", "'" + *t + "' is not a number");
    }
  }
  if (s.fluid && o.coupling == FluidCoupling::AddedMassOnly)
    std::cerr << "annulus simulate: fluid as buoyancy and added mass only (--fluid-model added-mass): "
                 "no film forces, no viscous torque\n";
  const nlohmann::json summary = nlohmann::json::parse(runSimulation(s, o));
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
                     "standard|fine] [--fluid-model two-way|added-mass] [--coupling-tolerance X] [--set KEY=VALUE ...] [--dry]",
                     "Full run: drill-string dynamics with Hertz contact and friction, two-way coupled to MPS "
                     "annulus strips when the scenario has a fluid block. Writes summary.json, timeseries.csv, "
                     "contact_profile.csv, SVG plots (torques, orbit, contact force, deviation angle, strip "
                     "velocity/pressure) and, with --vtk, VTU snapshots of the strips for ParaView.",
                     {"out", "fidelity", "fluid-model", "coupling-tolerance", "set"},
                     {"vtk", "json", "dry"},
                     run});

}  // namespace
}  // namespace annulus::cli
