#pragma once
// Quantities derived from a scenario, computed once, here (docs/physics.md sec. 1, 3, 7, 9).
#include <optional>

#include "annulus/core/constants.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus {

struct SectionProperties {
  double holeRadius_m = 0;            // R1
  double outerRadius_m = 0;           // R2
  double innerRadius_m = 0;           // Ri
  double radialClearance_m = 0;       // R1 - R2 (concentric)
  double steelArea_m2 = 0;            // A_s = pi (R2^2 - Ri^2)
  double boreArea_m2 = 0;             // A_i = pi Ri^2
  double outerArea_m2 = 0;            // A_o = pi R2^2
  double secondMoment_m4 = 0;         // I = pi/4 (R2^4 - Ri^4)
  double polarMoment_m4 = 0;          // J = 2 I
  double shearModulus_Pa = 0;         // G = E / (2 (1 + nu))
  double bendingStiffness_Nm2 = 0;    // EI
  double torsionalStiffness_Nm2 = 0;  // GJ
  double axialStiffness_N = 0;        // EA
  double steelMassPerLength_kg_m = 0;
  double polarInertiaPerLength_kg_m = 0;  // rho J
};

struct FluidLoading {
  double internalMassPerLength_kg_m = 0;      // rho_f A_i
  double confinementCoefficient = 0;          // C_m = (R1^2 + R2^2) / (R1^2 - R2^2)
  double annularAddedMassPerLength_kg_m = 0;  // C_m rho_f A_o
  double flowRate_m3_s = 0;
  double annularArea_m2 = 0;                    // pi (R1^2 - R2^2)
  double annularMeanVelocity_m_s = 0;           // Q / annular area
  double referenceKinematicViscosity_m2_s = 0;  // Newtonian nu, or apparent at the Couette rate
  double couetteReynolds = 0;                   // omega R2 c / nu
  double taylorNumber = 0;                      // omega^2 R2 c^3 / nu^2
  double axialReynolds = 0;                     // V (2c) / nu, hydraulic diameter 2c
  bool taylorVorticesExpected = false;          // Ta > 1700
};

struct ContactProperties {
  double equivalentRadius_m = 0;     // R0: 1/R0 = 1/R2 - 1/R1
  double effectiveModulus_Pa = 0;    // 1/E* = (1-nu1^2)/E1 + (1-nu2^2)/E2
  double hertzStiffness_N_m1_5 = 0;  // K = 4/3 E* sqrt(R0)
};

struct DerivedQuantities {
  SectionProperties section;
  std::optional<FluidLoading> fluid;
  ContactProperties contact;
  double omega_rad_s = 0;
  double buoyedWeightPerLength_N_m = 0;  // (rho_s A_s + rho_f A_i - rho_f A_o) g
  double dryWeightPerLength_N_m = 0;
  double softStringTorque_Nm = 0;         // mu w_b L R2 (horizontal, low side)
  double slidingSoftStringTorque_Nm = 0;  // mu w_b L R2 / sqrt(1 + mu^2) (contact climbs atan mu)
  double eulerBucklingLoad_N = 0;         // pinned-pinned pi^2 EI / L^2
};

DerivedQuantities derive(const Scenario& s);

// Sommerfeld number of the string as a journal bearing, S = (rho nu N / P) (R2 / c)^2, N in rev/s
// and P = w_b / (2 R2) the lateral load per projected area (docs/physics.md sec. 7); 0 when dry.
double sommerfeldNumber(const Scenario& s, const DerivedQuantities& d);

}  // namespace annulus
