#pragma once
// 3-D Euler-Bernoulli beam element between two 6-DOF nodes (x, y, z, sx, sy, phi each):
// cubic Hermite bending in the x-z and y-z planes, linear bar (z) and linear torsion shaft (phi).
// Standard element matrices (e.g. Przemieniecki, Theory of Matrix Structural Analysis, ch. 5, 11).
#include <Eigen/Dense>

#include "annulus/structure/model.hpp"

namespace annulus::structure {

using Matrix12 = Eigen::Matrix<double, 12, 12>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// Elastic stiffness: EI/l^3 Hermite bending in both planes, EA/l bar, GJ/l shaft.
Matrix12 elementStiffness(const BeamSection& e);
// Consistent mass: m l/420 Hermite bending (steel + lateral added mass), m l/6 bar (steel only:
// the fluid does not follow axial motion), rho J l/6 shaft.
Matrix12 elementMass(const BeamSection& e, bool includeAddedMass = true);
// Only the lateral added-mass part of elementMass (for projection on dry modes).
Matrix12 elementAddedMass(const BeamSection& e);
// Geometric stiffness of the axial force P (tension positive): P/(30 l) [36 3l -36 3l; ...].
Matrix12 elementGeometricStiffness(const BeamSection& e, double axialForce_N);
// Diagonal (HRZ) lumped mass of one element, as 12 nodal entries: m l/2 translations,
// m l^3/78 slopes (HRZ scaling of the consistent diagonal), rho J l/2 spin.
Eigen::Matrix<double, 12, 1> elementLumpedMass(const BeamSection& e);

}  // namespace annulus::structure
