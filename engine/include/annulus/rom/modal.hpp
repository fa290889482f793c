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
// All are merged, sorted by frequency and truncated to `count`.
#include <vector>

#include "annulus/geometry/derived.hpp"
#include "annulus/model/prediction.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus::rom {

std::vector<NaturalMode> analyticNaturalModes(const Scenario& s, const DerivedQuantities& d,
                                              int count);

// Allocation-free form for the hot path: writes up to `capacity` modes, returns how many.
int analyticNaturalModes(const Scenario& s, const DerivedQuantities& d, int count, NaturalMode* out,
                         int capacity);

}  // namespace annulus::rom
