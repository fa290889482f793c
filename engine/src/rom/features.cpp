#include "annulus/rom/features.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/constants.hpp"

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

double averagingWindow_s(const FeatureParameters& p) {
  return std::max(0.0, p.endTime_s - p.averagingStart_s);
}

FeatureVector dimensionlessGroups(const FeatureParameters& p) {
  FeatureVector f{};
  f[0] = std::log10(p.sommerfeldNumber + 1e-6);
  f[1] = p.hasFluidLoading ? std::log10(1.0 + p.taylorNumber) : 0.0;
  f[2] = p.hasFluidLoading ? std::log10(1.0 + p.axialReynolds) : 0.0;
  f[3] = p.hasFluid ? p.fluidDensity_kg_m3 / p.steelDensity_kg_m3 : 0.0;
  f[4] = p.frictionCoefficient;
  f[5] = p.formationYoungsModulus_Pa / p.steelYoungsModulus_Pa;
  f[6] = p.feedForce_N / p.eulerBucklingLoad_N;
  f[7] = p.pumpPressure_Pa * p.boreArea_m2 / p.eulerBucklingLoad_N;
  return f;
}

OutputVector softStringBaseline(const FeatureParameters& p) {
  const double mu = p.frictionCoefficient;
  const double lateralWeight_N_m =
      p.buoyedWeightPerLength_N_m * std::sin(p.inclination_deg * kPi / 180.0);
  const double window_s = averagingWindow_s(p);
  const double omega = std::abs(p.omega_rad_s);
  OutputVector y{};
  y[0] = p.slidingSoftStringTorque_Nm;
  y[1] = std::atan(mu) * 180.0 / kPi;
  y[2] = y[0] * omega * window_s / p.length_m;
  y[3] = (y[0] + p.sealTorque_Nm) * omega * window_s;
  y[4] = lateralWeight_N_m * p.length_m / std::sqrt(1.0 + mu * mu);
  return y;
}

OutputVector outputWorkScale(const FeatureParameters& p) {
  const double omega = std::max(std::abs(p.omega_rad_s), 2.0 * kPi / 60.0);
  const double window_s = averagingWindow_s(p);
  OutputVector w{};
  w.fill(1.0);
  // A zero window (no averaging) leaves the energies at zero whatever the torque: no scaling.
  if (window_s > 0.0) {
    w[2] = omega * window_s / p.length_m;
    w[3] = omega * window_s;
  }
  return w;
}

}  // namespace annulus::rom
