#pragma once
// Natural frequencies at an operating point. Until the structure module's FE modal analysis is
// merged, this is the closed-form model of docs/physics.md sec. 7, stated here so nobody mistakes
// it for the FE result:
//  - lateral: pinned-pinned Euler-Bernoulli beam on a distributed lateral support k_s,
//    omega_n^2 = (EI k_n^4 + P k_n^2 + k_s) / m, k_n = n pi / L, with the wet mass per length
//    m = steel + internal fluid + confined-annulus added mass (C_m rho_f pi R2^2) and the effective
//    tension P = -F_feed - p_pump A_i (feed compresses the string; internal pressure lowers the
//    effective tension, Lubinski). Modes with omega_n^2 <= 0 are buckled and skipped;
//  - torsional: fixed (top drive) - free (bit), f_n = (2n - 1) / (4 L) sqrt(GJ / (rho_s J));
//  - axial: fixed - free, f_n = (2n - 1) / (4 L) sqrt(EA / (m_steel + m_internal)).
// All are merged, sorted by frequency and truncated to `count`. The model reads only
// ModalParameters, built from a scenario in annulus/rom/parameters_from_scenario.hpp
// (modalParametersFromScenario).
#include <vector>

#include "annulus/model/prediction.hpp"

namespace annulus::rom {

// What the closed-form modes read (SI units): the section of annulus/geometry/derived.hpp, the
// fluid's mass per length when the scenario has fluid, the loads and the lateral support.
struct ModalParameters {
  double length_m = 0;  // string length L
  double steelMassPerLength_kg_m = 0;
  double bendingStiffness_Nm2 = 0;            // EI
  double torsionalStiffness_Nm2 = 0;          // GJ
  double polarInertiaPerLength_kg_m = 0;      // rho_s J
  double axialStiffness_N = 0;                // EA
  double boreArea_m2 = 0;                     // A_i
  bool hasFluidLoading = false;               // DerivedQuantities::fluid present
  double internalMassPerLength_kg_m = 0;      // when hasFluidLoading
  double annularAddedMassPerLength_kg_m = 0;  // when hasFluidLoading
  double feedForce_N = 0;
  double pumpPressure_Pa = 0;
  double supportStiffness_N_m2 = 0;  // k_s
};

std::vector<NaturalMode> analyticNaturalModes(const ModalParameters& p, int count);

// Allocation-free form for the hot path: writes up to `capacity` modes, returns how many.
int analyticNaturalModes(const ModalParameters& p, int count, NaturalMode* out, int capacity);

}  // namespace annulus::rom
