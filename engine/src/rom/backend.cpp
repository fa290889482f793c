#include "annulus/rom/backend.hpp"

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

std::unique_ptr<RunBackend> makeRunBackend(const std::string& name) {
  if (name == "analytic") return std::make_unique<AnalyticBackend>();
  throw InputError("backend", "unknown run backend '" + name +
                                  "'; known: analytic (test backend; the coupled solver backend "
                                  "is not integrated yet)");
}

}  // namespace annulus::rom
