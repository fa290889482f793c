#pragma once
// Global matrices of the chain, as block-tridiagonal (recursive path) or general sparse
// (sparse path, modal analysis, and the ROM engineer's projections). Global DOF index of
// (node, dof) is 6 node + dof.
#include <Eigen/Sparse>
#include <functional>
#include <vector>

#include "annulus/structure/block_tridiagonal.hpp"

namespace annulus::structure {

using SparseMatrix = Eigen::SparseMatrix<double>;
using ElementMatrixFn = std::function<Matrix12(const BeamSection&)>;

BlockTridiagonal assembleBlocks(const StructureModel& m, const ElementMatrixFn& fn);
SparseMatrix assembleSparse(const StructureModel& m, const ElementMatrixFn& fn);

// The matrices the modal analysis and the modal ROM need, separately so that the fluid and
// load parts can be projected on the dry modes: K_total = K + Kg + Ks, M_total = M + Ma.
struct StructuralMatrices {
  SparseMatrix dryMass_kg;              // steel consistent mass + lumped nodal masses
  SparseMatrix addedMass_kg;            // internal fluid + confined-annulus added mass (lateral)
  SparseMatrix stiffness_N_m;           // elastic
  SparseMatrix geometricStiffness_N_m;  // from each element's effective tension axialForce_N
  SparseMatrix supportStiffness_N_m;    // wellbore as lateral spring supports (modal)
};

// Geometric stiffness of a uniform unit effective tension (1 N) in every element: Kg is linear in
// the axial force, so Kg(T) = T * this (ROM: axial load and pump pressure through T_eff).
SparseMatrix assembleGeometricStiffnessPerUnitTension(const StructureModel& m);

// supportStiffness_N_m2: radial springs per unit length, spread uniformly over an arc of
// supportAngle_deg centred on the low side (-y): k_yy = k (a + sin a) / (2a),
// k_xx = k (a - sin a) / (2a) for the arc a, lumped to nodes by tributary length.
StructuralMatrices assembleStructuralMatrices(const StructureModel& m,
                                              double supportStiffness_N_m2 = 0.0,
                                              double supportAngle_deg = 20.0);

// Global indices of the constrained DOFs, sorted.
std::vector<int> constrainedDofs(const StructureModel& m);

// Diagonal lumped mass (HRZ) of the whole chain, with nodal masses.
Eigen::VectorXd lumpedMass(const StructureModel& m);

}  // namespace annulus::structure
