#include "annulus/rom/backend.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "annulus/core/error.hpp"
#include "annulus/coupling/simulation.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/rom/features.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"
#include "annulus/run/checkpoint.hpp"
#include "annulus/version.hpp"

namespace annulus::rom {

std::string runResultToJson(const RunResult& r) {
  if (!r.failure.empty())
    return nlohmann::json{{"failed", r.failure}, {"wall_time_s", r.wallTime_s}}.dump(2);
  const nlohmann::json j = {{"friction_torque_Nm", r.frictionTorque_Nm},
                            {"drive_torque_Nm", r.driveTorque_Nm},
                            {"deviation_angle_deg", r.deviationAngle_deg},
                            {"contact_force_N", r.contactForce_N},
                            {"sfed_J_per_m", r.sfed_J_per_m},
                            {"tree_J", r.tree_J},
                            {"tree_J_per_m", r.tree_J_per_m},
                            {"wall_time_s", r.wallTime_s}};
  return j.dump(2);
}

RunResult runResultFromJson(const std::string& text, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(where, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(where, "must be a JSON object of run figures");
  if (j.contains("failed")) {
    RunResult f;
    f.failure = j["failed"].is_string() ? j["failed"].get<std::string>() : j["failed"].dump();
    if (f.failure.empty()) f.failure = "failed (no reason recorded)";
    if (j.contains("wall_time_s") && j["wall_time_s"].is_number())
      f.wallTime_s = j["wall_time_s"].get<double>();
    return f;
  }
  ProblemList p;
  auto num = [&](const char* key, bool required) {
    if (!j.contains(key)) {
      if (required) p.add(where + "." + key, "missing");
      return 0.0;
    }
    const auto& v = j.at(key);
    if (!v.is_number() || !std::isfinite(v.get<double>())) {
      p.add(where + "." + key, "must be a finite number, got " + v.dump());
      return 0.0;
    }
    return v.get<double>();
  };
  RunResult r;
  r.frictionTorque_Nm = num("friction_torque_Nm", true);
  r.driveTorque_Nm = num("drive_torque_Nm", true);
  r.deviationAngle_deg = num("deviation_angle_deg", true);
  r.contactForce_N = num("contact_force_N", true);
  r.sfed_J_per_m = num("sfed_J_per_m", true);
  r.tree_J = num("tree_J", true);
  r.tree_J_per_m = num("tree_J_per_m", true);
  r.wallTime_s = num("wall_time_s", false);
  p.throwIfAny();
  return r;
}

std::string RunBackend::incompatibility(const Scenario&, const std::string&) const {
  return "the " + name() + " backend does not take runs made by the full solver";
}

namespace {

nlohmann::json parseSummary(const std::string& summaryJson, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(summaryJson);
  } catch (const std::exception& e) {
    throw InputError(where, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(where, "not a JSON object (is this a summary.json?)");
  return j;
}

RunResult runResultOf(const nlohmann::json& j, const std::string& where) {
  ProblemList p;
  auto mean = [&](const char* k) {
    if (!j.contains(k) || !j[k].is_object() || !j[k].contains("mean") ||
        !j[k]["mean"].is_number()) {
      p.add(where + "." + k + ".mean", "missing or not a number (is this a summary.json?)");
      return 0.0;
    }
    return j[k]["mean"].get<double>();
  };
  auto num = [&](const char* k) {
    if (!j.contains(k) || !j[k].is_number()) {
      p.add(where + "." + k, "missing or not a number (is this a summary.json?)");
      return 0.0;
    }
    return j[k].get<double>();
  };
  RunResult r;
  r.frictionTorque_Nm = mean("friction_torque_Nm");
  r.driveTorque_Nm = mean("drive_torque_Nm");
  r.deviationAngle_deg = mean("deviation_angle_deg");
  r.contactForce_N = mean("contact_force_N");
  r.sfed_J_per_m = num("sfed_J_per_m");
  r.tree_J = num("tree_J");
  r.tree_J_per_m = num("tree_J_per_m");
  if (j.contains("solver") && j["solver"].contains("wall_time_s") &&
      j["solver"]["wall_time_s"].is_number())
    r.wallTime_s = j["solver"]["wall_time_s"].get<double>();
  p.throwIfAny();
  return r;
}

double numberAt(const nlohmann::json& j, const char* pointer) {
  const nlohmann::json::json_pointer ptr(pointer);
  return j.contains(ptr) && j.at(ptr).is_number() ? j.at(ptr).get<double>() : std::nan("");
}

}  // namespace

RunResult runResultFromSummary(const std::string& summaryJson, const std::string& where) {
  return runResultOf(parseSummary(summaryJson, where), where);
}

SummaryIdentity summaryIdentity(const std::string& summaryJson, const std::string& where) {
  const nlohmann::json j = parseSummary(summaryJson, where);
  SummaryIdentity id;
  if (j.contains("scenario_hash") && j["scenario_hash"].is_string())
    id.scenarioHash = j["scenario_hash"].get<std::string>();
  if (j.contains("solver") && j["solver"].is_object() && j["solver"].contains("fluid_model") &&
      j["solver"]["fluid_model"].is_string())
    id.fluidModel = j["solver"]["fluid_model"].get<std::string>();
  return id;
}

SummaryFigures summaryFigures(const std::string& summaryJson, const std::string& where) {
  const nlohmann::json j = parseSummary(summaryJson, where);
  SummaryFigures f;
  f.run = runResultOf(j, where);
  f.lateralDisplacementMean_m = numberAt(j, "/lateral_displacement_m/mean");
  f.kineticEnergyMax_J = numberAt(j, "/kinetic_energy_J/max");
  f.couplingMeanIterationsPerStep = numberAt(j, "/coupling/mean_iterations_per_step");
  return f;
}

RunResult AnalyticBackend::run(const Scenario& s) const {
  const auto t0 = std::chrono::steady_clock::now();
  const DerivedQuantities d = derive(s);
  const FeatureParameters fp = featureParametersFromScenario(s, d);
  const OutputVector base = softStringBaseline(fp);
  const double S = sommerfeldNumber(s, d);
  const double liftFraction = S / (S + 0.05);
  const double V = d.fluid ? d.fluid->annularMeanVelocity_m_s : 0.0;
  const double flowFactor = 1.0 - 0.3 * V / (V + 1.0);
  const double normalScale =
      (1.0 - liftFraction) * flowFactor * (fine_ ? 1.0 - 0.03 * liftFraction : 1.0);
  const double omega = std::abs(d.omega_rad_s);
  const double window_s = averagingWindow_s(fp);
  double viscousTorque_Nm = 0.0;
  if (s.fluid && d.fluid) {
    const double R1 = d.section.holeRadius_m, R2 = d.section.outerRadius_m;
    const double mu_Pa_s = s.fluid->density_kg_m3 * d.fluid->referenceKinematicViscosity_m2_s;
    viscousTorque_Nm =
        4.0 * kPi * mu_Pa_s * omega * R2 * R2 * R1 * R1 / (R1 * R1 - R2 * R2) * s.string.length_m;
  }
  RunResult r;
  r.frictionTorque_Nm = base[0] * normalScale;
  r.driveTorque_Nm = r.frictionTorque_Nm + viscousTorque_Nm + s.operation.sealTorque_Nm;
  r.deviationAngle_deg = base[1] * (1.0 - liftFraction) - 60.0 * liftFraction;
  if (fine_) r.deviationAngle_deg = 0.75 * r.deviationAngle_deg + 3.0 * liftFraction;
  r.contactForce_N = base[4] * normalScale;
  r.sfed_J_per_m = r.frictionTorque_Nm * omega * window_s / s.string.length_m;
  r.tree_J = r.driveTorque_Nm * omega * window_s;
  r.tree_J_per_m = r.tree_J / s.string.length_m;
  r.wallTime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace {

// A real run of the engine (annulus/coupling/simulation.hpp) at a fidelity preset: "coupled" is
// the two-way structure + MPS solver; "structure" the same drill-string dynamics with the fluid as
// buoyancy and potential-flow added mass only (no film forces, no viscous torque).
class SimulationBackend final : public RunBackend {
 public:
  SimulationBackend(FluidCoupling coupling, Fidelity fidelity,
                    std::shared_ptr<coupling::StripComm> comm)
      : coupling_(coupling), fidelity_(fidelity), comm_(std::move(comm)) {}
  std::string name() const override {
    return std::string(coupling_ == FluidCoupling::TwoWay ? "coupled" : "structure") + ":" +
           toString(fidelity_);
  }
  std::string version() const override { return std::string(kVersion) + "+" + gitCommit(); }
  RunResult run(const Scenario& scenario) const override { return run(scenario, RunControl{}); }
  RunResult run(const Scenario& scenario, const RunControl& control) const override {
    const auto t0 = std::chrono::steady_clock::now();
    SimulationOptions o;
    o.coupling = coupling_;
    o.couplingOptions.comm = comm_;
    const Scenario s = applyFidelity(scenario, fidelity_);
    // Ranks sharing strips checkpoint through `annulus simulate` itself; here one process.
    const std::string summary = control.workDir.empty() || comm_
                                    ? runSimulation(s, o)
                                    : runCheckpointed(s, std::move(o), control);
    RunResult r = runResultFromSummary(summary, "run summary");
    r.wallTime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

  std::string incompatibility(const Scenario& requested,
                              const std::string& summaryJson) const override {
    const SummaryIdentity id = summaryIdentity(summaryJson, "summary");
    if (id.scenarioHash.empty() || id.fluidModel.empty())
      return "it has no scenario_hash or solver.fluid_model (not a summary.json of this engine)";
    const std::string& fm = id.fluidModel;
    const bool twoWay = isTwoWayFluidModelText(fm);
    if (twoWay != (coupling_ == FluidCoupling::TwoWay))
      return "its fluid model is '" + fm + "' but the " + name() + " backend runs " +
             (coupling_ == FluidCoupling::TwoWay ? "two-way MPS strips"
                                                 : "added mass and buoyancy only");
    const std::string want = scenarioHash(applyFidelity(requested, fidelity_));
    const std::string& got = id.scenarioHash;
    if (want != got)
      return "its scenario (hash " + got.substr(0, 12) +
             ") is not the calibration's base scenario at this "
             "operating point with the " +
             toString(fidelity_) + " preset (hash " + want.substr(0, 12) +
             "): geometry, fluid or resolution differ";
    return "";
  }

 private:
  // The run in control.workDir with checkpoints, continued from the newest valid one there; a
  // checkpoint that cannot be continued (InputError: another build or scenario) is removed and
  // the run made afresh. The directory goes once the run has finished.
  static std::string runCheckpointed(const Scenario& s, SimulationOptions o,
                                     const RunControl& control) {
    namespace fs = std::filesystem;
    const fs::path dir = control.workDir;
    fs::create_directories(dir);
    o.outDir = dir.string();
    o.checkpointWall_s = control.checkpointWall_s;
    // Removed once the run ends, finished or failed (a failed run is cached as failed and not
    // repeated); left behind, it would cost disk only, never the result.
    const auto removeDir = [&dir] {
      std::error_code ec;
      fs::remove_all(dir, ec);
    };
    std::string summary;
    try {
      if (run::newestCheckpointHeader(dir)) {
        SimulationOptions resumed = o;
        resumed.resume = true;
        resumed.resumed = control.resumed;
        try {
          summary = runSimulation(s, resumed);
        } catch (const InputError& e) {
          if (control.refused) control.refused(e.what());
          run::removeCheckpoints(dir);
        }
      }
      if (summary.empty()) summary = runSimulation(s, o);
    } catch (...) {
      removeDir();
      throw;
    }
    removeDir();
    return summary;
  }

  FluidCoupling coupling_;
  Fidelity fidelity_;
  std::shared_ptr<coupling::StripComm> comm_;
};

}  // namespace

std::unique_ptr<RunBackend> makeRunBackend(const std::string& name,
                                           std::shared_ptr<coupling::StripComm> comm) {
  if (name == "analytic") return std::make_unique<AnalyticBackend>();
  if (name == "analytic:fine") return std::make_unique<AnalyticBackend>(true);
  // "coupled" / "structure", optionally ":calibration" | ":standard" | ":fine" (default
  // calibration).
  const auto colon = name.find(':');
  const std::string kind = name.substr(0, colon);
  const std::string preset = colon == std::string::npos ? "calibration" : name.substr(colon + 1);
  const std::optional<Fidelity> parsed = fidelityFromString(preset);
  if (!parsed || *parsed == Fidelity::AsGiven)
    throw InputError("backend", "unknown fidelity '" + preset +
                                    "'; known: calibration, calibration_fine, standard, fine");
  const Fidelity f = *parsed;
  if (kind == "coupled")
    return std::make_unique<SimulationBackend>(FluidCoupling::TwoWay, f, std::move(comm));
  if (kind == "structure")
    return std::make_unique<SimulationBackend>(FluidCoupling::AddedMassOnly, f, nullptr);
  throw InputError("backend", "unknown run backend '" + name +
                                  "'; known: coupled[:preset], structure[:preset], analytic, "
                                  "analytic:fine (test backends)");
}

}  // namespace annulus::rom
