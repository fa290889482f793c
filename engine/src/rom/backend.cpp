#include "annulus/rom/backend.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "annulus/coupling/simulation.hpp"
#include "annulus/version.hpp"

#include <chrono>
#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/rom/features.hpp"

namespace annulus::rom {

RunResult AnalyticBackend::run(const Scenario& s) const {
  const auto t0 = std::chrono::steady_clock::now();
  const DerivedQuantities d = derive(s);
  const OutputVector base = softStringBaseline(s, d);
  const double S = sommerfeldNumber(s, d);
  const double liftFraction = S / (S + 0.05);
  const double V = d.fluid ? d.fluid->annularMeanVelocity_m_s : 0.0;
  const double flowFactor = 1.0 - 0.3 * V / (V + 1.0);
  const double normalScale = (1.0 - liftFraction) * flowFactor;
  const double omega = std::abs(d.omega_rad_s);
  const double window_s = averagingWindow_s(s);
  double viscousTorque_Nm = 0.0;
  if (s.fluid && d.fluid) {
    const double R1 = d.section.holeRadius_m, R2 = d.section.outerRadius_m;
    const double mu_Pa_s = s.fluid->density_kg_m3 * d.fluid->referenceKinematicViscosity_m2_s;
    viscousTorque_Nm = 4.0 * kPi * mu_Pa_s * omega * R2 * R2 * R1 * R1 / (R1 * R1 - R2 * R2) *
                       s.string.length_m;
  }
  RunResult r;
  r.frictionTorque_Nm = base[0] * normalScale;
  r.driveTorque_Nm = r.frictionTorque_Nm + viscousTorque_Nm + s.operation.sealTorque_Nm;
  r.deviationAngle_deg = base[1] * (1.0 - liftFraction) - 60.0 * liftFraction;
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
  SimulationBackend(FluidCoupling coupling, Fidelity fidelity) : coupling_(coupling), fidelity_(fidelity) {}
  std::string name() const override {
    return std::string(coupling_ == FluidCoupling::TwoWay ? "coupled" : "structure") + ":" + toString(fidelity_);
  }
  std::string version() const override { return std::string(kVersion) + "+" + kGitCommit; }
  RunResult run(const Scenario& scenario) const override {
    const auto t0 = std::chrono::steady_clock::now();
    SimulationOptions o;
    o.coupling = coupling_;
    const nlohmann::json j = nlohmann::json::parse(runSimulation(applyFidelity(scenario, fidelity_), o));
    auto mean = [&](const char* k) {
      const auto& v = j.at(k).at("mean");
      if (!v.is_number()) throw std::runtime_error(std::string("run produced no ") + k);
      return v.get<double>();
    };
    RunResult r;
    r.frictionTorque_Nm = mean("friction_torque_Nm");
    r.driveTorque_Nm = mean("drive_torque_Nm");
    r.deviationAngle_deg = mean("deviation_angle_deg");
    r.contactForce_N = mean("contact_force_N");
    r.sfed_J_per_m = j.at("sfed_J_per_m").get<double>();
    r.tree_J = j.at("tree_J").get<double>();
    r.tree_J_per_m = j.at("tree_J_per_m").get<double>();
    r.wallTime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  FluidCoupling coupling_;
  Fidelity fidelity_;
};

}  // namespace

std::unique_ptr<RunBackend> makeRunBackend(const std::string& name) {
  if (name == "analytic") return std::make_unique<AnalyticBackend>();
  // "coupled" / "structure", optionally ":calibration" | ":standard" | ":fine" (default calibration).
  const auto colon = name.find(':');
  const std::string kind = name.substr(0, colon);
  const std::string preset = colon == std::string::npos ? "calibration" : name.substr(colon + 1);
  Fidelity f = Fidelity::Calibration;
  if (preset == "standard") f = Fidelity::Standard;
  else if (preset == "fine") f = Fidelity::Fine;
  else if (preset != "calibration")
    throw InputError("backend", "unknown fidelity '" + preset + "'; known: calibration, standard, fine");
  if (kind == "coupled") return std::make_unique<SimulationBackend>(FluidCoupling::TwoWay, f);
  if (kind == "structure") return std::make_unique<SimulationBackend>(FluidCoupling::AddedMassOnly, f);
  throw InputError("backend", "unknown run backend '" + name +
                                  "'; known: coupled[:preset], structure[:preset], analytic (test backend)");
}

}  // namespace annulus::rom
