#pragma once
// Modal analysis: the lowest modes of the sparse generalised eigenproblem (K + Kg + Ks) x =
// omega^2 (M + Ma) x on the unconstrained DOFs, by Spectra shift-invert over an Eigen sparse
// LDL^T factorisation of K - sigma M (docs/design.md "Structure"; docs/physics.md sec. 6, 7).
// The gyroscopic coupling is not in the modal problem (it would make it quadratic); at the
// study's speeds it splits forward/backward whirl by far less than the fluid effects.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "annulus/structure/model.hpp"

namespace annulus::structure {

enum class ModeKind { Lateral, Torsional, Axial };
const char* toString(ModeKind k);

struct Mode {
  double frequency_Hz = 0;        // signed: negative when the eigenvalue is negative (buckled)
  double eigenvalue_rad2_s2 = 0;  // omega^2
  ModeKind kind = ModeKind::Lateral;
  // Kinetic-energy fractions of the mass-normalised shape by DOF group.
  double lateralFraction = 0, torsionalFraction = 0, axialFraction = 0;
  Eigen::VectorXd shape;  // full DOF vector (constrained DOFs zero), mass-normalised
};

struct ModalOptions {
  int modes = 10;
  bool includeAddedMass = true;           // the element's lateral fluid added mass
  bool includeGeometricStiffness = true;  // effective tension of each element
  double supportStiffness_N_m2 = 0;       // wellbore as spring supports
  double supportAngle_deg = 20;
  double shift_rad2_s2 = -0.1;  // sigma below the lowest eigenvalue
};

// Throws std::runtime_error if the eigen-solver does not converge.
std::vector<Mode> computeModes(const StructureModel& m, const ModalOptions& o);

}  // namespace annulus::structure
