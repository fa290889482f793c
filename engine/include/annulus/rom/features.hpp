#pragma once
// Physics-informed dimensionless inputs of the surrogate (docs/design.md "Reduced-order model") and
// the analytic soft-string baseline whose correction the GP learns.
#include <array>

#include "annulus/geometry/derived.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus::rom {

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

FeatureVector dimensionlessGroups(const Scenario& s, const DerivedQuantities& d);

// Output order of the surrogate (keys as in summary.json, docs/interfaces.md).
const std::array<const char*, kOutputCount>& outputNames();
using OutputVector = std::array<double, kOutputCount>;

// Analytic soft-string baseline (docs/physics.md sec. 7 and 9), dry contact mechanics with the
// fluid's buoyancy only: torque mu w_b L R2 / sqrt(1 + mu^2) (string climbed to atan mu), deviation
// atan mu (to the right, rotation clockwise looking downhole), SFED = T omega t_avg / L, TREE = (T
// + T_seal) omega t_avg over the averaging window t_avg, contact force = w_b L / sqrt(1 + mu^2).
OutputVector softStringBaseline(const Scenario& s, const DerivedQuantities& d);

double averagingWindow_s(const Scenario& s);

// What the GP's target of each output is divided by (target "residual_to_soft_string_per_work"):
// the energy outputs are a torque times the angle turned in the window, SFED = T_eq omega t_avg / L
// and TREE = T_eq omega t_avg, so they are learnt as that equivalent torque T_eq (N m), which
// follows the friction and drive torque in every regime; the rpm, which no dimensionless input
// carries alone, then leaves the target. 1 for the other outputs. omega is floored at 1 rpm so
// that a 0 rpm query stays finite (the calibrated envelope starts at 100 rpm).
OutputVector outputWorkScale(const Scenario& s, const DerivedQuantities& d);
// Friction torque, SFED, TREE and contact force cannot be negative; the deviation angle can.
// A served mean of a non-negative output is floored at 0 (a GP fitted across the floating regime,
// where they approach 0, can dip below it); its std is left as the GP gives it.
inline constexpr bool outputIsNonNegative(int k) { return k != 1; }
inline constexpr const char* kTargetResidual = "residual_to_soft_string";
inline constexpr const char* kTargetResidualPerWork = "residual_to_soft_string_per_work";

}  // namespace annulus::rom
