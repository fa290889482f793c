#include "annulus/rom/features.hpp"

#include <algorithm>
#include <cmath>

namespace annulus::rom {

const std::array<const char*, kFeatureCount>& featureNames() {
  static const std::array<const char*, kFeatureCount> names = {
      "log10_sommerfeld",        "log10_1p_taylor",
      "log10_1p_axial_reynolds", "buoyancy_ratio",
      "friction_coefficient",    "formation_stiffness_ratio",
      "feed_over_buckling_load", "pressure_load_over_buckling_load"};
  return names;
}

const std::array<const char*, kOutputCount>& outputNames() {
  static const std::array<const char*, kOutputCount> names = {
      "friction_torque_Nm", "deviation_angle_deg", "sfed_J_per_m", "tree_J", "contact_force_N"};
  return names;
}

double averagingWindow_s(const Scenario& s) {
  return std::max(0.0, s.simulation.endTime_s - s.simulation.averagingStart_s);
}

FeatureVector dimensionlessGroups(const Scenario& s, const DerivedQuantities& d) {
  FeatureVector f{};
  f[0] = std::log10(sommerfeldNumber(s, d) + 1e-6);
  f[1] = d.fluid ? std::log10(1.0 + d.fluid->taylorNumber) : 0.0;
  f[2] = d.fluid ? std::log10(1.0 + d.fluid->axialReynolds) : 0.0;
  f[3] = s.fluid ? s.fluid->density_kg_m3 / s.string.material.density_kg_m3 : 0.0;
  f[4] = s.contact.frictionCoefficient;
  f[5] = s.well.formation.youngsModulus_Pa / s.string.material.youngsModulus_Pa;
  f[6] = s.operation.feedForce_N / d.eulerBucklingLoad_N;
  f[7] = s.operation.pumpPressure_Pa * d.section.boreArea_m2 / d.eulerBucklingLoad_N;
  return f;
}

OutputVector softStringBaseline(const Scenario& s, const DerivedQuantities& d) {
  const double mu = s.contact.frictionCoefficient;
  const double lateralWeight_N_m =
      d.buoyedWeightPerLength_N_m * std::sin(s.well.inclination_deg * kPi / 180.0);
  const double window_s = averagingWindow_s(s);
  const double omega = std::abs(d.omega_rad_s);
  OutputVector y{};
  y[0] = d.slidingSoftStringTorque_Nm;
  y[1] = std::atan(mu) * 180.0 / kPi;
  y[2] = y[0] * omega * window_s / s.string.length_m;
  y[3] = (y[0] + s.operation.sealTorque_Nm) * omega * window_s;
  y[4] = lateralWeight_N_m * s.string.length_m / std::sqrt(1.0 + mu * mu);
  return y;
}

OutputVector outputWorkScale(const Scenario& s, const DerivedQuantities& d) {
  const double omega = std::max(std::abs(d.omega_rad_s), 2.0 * kPi / 60.0);
  const double window_s = averagingWindow_s(s);
  OutputVector w{};
  w.fill(1.0);
  // A zero window (no averaging) leaves the energies at zero whatever the torque: no scaling.
  if (window_s > 0.0) {
    w[2] = omega * window_s / s.string.length_m;
    w[3] = omega * window_s;
  }
  return w;
}

}  // namespace annulus::rom
