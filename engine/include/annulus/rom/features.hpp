#pragma once
// Physics-informed dimensionless inputs of the surrogate (docs/design.md "Reduced-order model") and
// the analytic soft-string baseline whose correction the GP learns.
// It reads only FeatureParameters, built from a scenario in
// annulus/rom/parameters_from_scenario.hpp (featureParametersFromScenario).
#include <array>

namespace annulus::rom {

// What the features, the baseline and the work scale read of one operating point (SI units).
struct FeatureParameters {
  // Of the derived quantities (annulus/geometry/derived.hpp).
  double sommerfeldNumber = 0;     // sommerfeldNumber(s, d)
  bool hasFluidLoading = false;    // DerivedQuantities::fluid present
  double taylorNumber = 0;         // FluidLoading::taylorNumber (when hasFluidLoading)
  double axialReynolds = 0;        // FluidLoading::axialReynolds (when hasFluidLoading)
  double boreArea_m2 = 0;          // SectionProperties::boreArea_m2
  double eulerBucklingLoad_N = 0;  // pi^2 EI / L^2
  double buoyedWeightPerLength_N_m = 0;
  double omega_rad_s = 0;  // top-drive speed
  double slidingSoftStringTorque_Nm = 0;
  // Of the scenario.
  bool hasFluid = false;          // the scenario has a fluid block
  double fluidDensity_kg_m3 = 0;  // when hasFluid
  double steelDensity_kg_m3 = 0;
  double steelYoungsModulus_Pa = 0;
  double formationYoungsModulus_Pa = 0;
  double frictionCoefficient = 0;
  double feedForce_N = 0;
  double pumpPressure_Pa = 0;
  double sealTorque_Nm = 0;
  double inclination_deg = 0;
  double length_m = 0;  // string length
  double endTime_s = 0;
  double averagingStart_s = 0;
};

inline constexpr int kFeatureCount = 8;
inline constexpr int kOutputCount = 5;

// The groups, in the artifact's order:
//  0 log10(Sommerfeld + 1e-6), sommerfeldNumber in annulus/geometry/derived.hpp
//  1 log10(1 + Taylor number omega^2 R2 c^3 / nu^2)
//  2 log10(1 + axial Reynolds number V 2c / nu)
//  3 buoyancy ratio rho_f / rho_steel
//  4 string-wall friction coefficient
//  5 formation stiffness ratio E_formation / E_steel
//  6 feed force over the Euler buckling load pi^2 EI / L^2
//  7 pump-pressure load p A_i over the Euler load: internal pressure lowers the effective tension
//    (Lubinski), the mechanism of the pressure effect on the modes
const std::array<const char*, kFeatureCount>& featureNames();
using FeatureVector = std::array<double, kFeatureCount>;

FeatureVector dimensionlessGroups(const FeatureParameters& p);

// Output order of the surrogate (keys as in summary.json, docs/interfaces.md).
const std::array<const char*, kOutputCount>& outputNames();
using OutputVector = std::array<double, kOutputCount>;

// Analytic soft-string baseline (docs/physics.md sec. 7 and 9), dry contact mechanics with the
// fluid's buoyancy only: torque mu w_b L R2 / sqrt(1 + mu^2) (string climbed to atan mu), deviation
// atan mu (to the right, rotation clockwise looking downhole), SFED = T omega t_avg / L, TREE = (T
// + T_seal) omega t_avg over the averaging window t_avg, contact force = w_b L / sqrt(1 + mu^2).
OutputVector softStringBaseline(const FeatureParameters& p);

// max(0, end time - averaging start).
double averagingWindow_s(const FeatureParameters& p);

// What the GP's target of each output is divided by (target "residual_to_soft_string_per_work"):
// the energy outputs are a torque times the angle turned in the window, SFED = T_eq omega t_avg / L
// and TREE = T_eq omega t_avg, so they are learnt as that equivalent torque T_eq (N m), which
// follows the friction and drive torque in every regime; the rpm, which no dimensionless input
// carries alone, then leaves the target. 1 for the other outputs. omega is floored at 1 rpm so
// that a 0 rpm query stays finite (the calibrated envelope starts at 100 rpm).
OutputVector outputWorkScale(const FeatureParameters& p);
// Friction torque, SFED, TREE and contact force cannot be negative; the deviation angle can.
// A served mean of a non-negative output is floored at 0 (a GP fitted across the floating regime,
// where they approach 0, can dip below it); its std is left as the GP gives it.
inline constexpr bool outputIsNonNegative(int k) { return k != 1; }
inline constexpr const char* kTargetResidual = "residual_to_soft_string";
inline constexpr const char* kTargetResidualPerWork = "residual_to_soft_string_per_work";

}  // namespace annulus::rom
