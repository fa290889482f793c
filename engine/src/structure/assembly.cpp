#include "annulus/structure/assembly.hpp"

#include <algorithm>
#include <cmath>

namespace annulus::structure {

BlockTridiagonal assembleBlocks(const StructureModel& m, const ElementMatrixFn& fn) {
  BlockTridiagonal a(m.nodes);
  for (int e = 0; e < m.nodes - 1; ++e) a.addElement(e, fn(m.elements[e]));
  return a;
}

SparseMatrix assembleSparse(const StructureModel& m, const ElementMatrixFn& fn) {
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(144 * std::max(m.nodes - 1, 0)));
  for (int e = 0; e < m.nodes - 1; ++e) {
    const Matrix12 k = fn(m.elements[e]);
    for (int c = 0; c < 12; ++c)
      for (int r = 0; r < 12; ++r)
        if (k(r, c) != 0.0) t.emplace_back(6 * e + r, 6 * e + c, k(r, c));
  }
  SparseMatrix a(m.dofs(), m.dofs());
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

namespace {
SparseMatrix nodalDiagonal(const StructureModel& m, const std::function<Vector6(int)>& fn) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < m.nodes; ++i) {
    const Vector6 d = fn(i);
    for (int k = 0; k < 6; ++k)
      if (d(k) != 0.0) t.emplace_back(6 * i + k, 6 * i + k, d(k));
  }
  SparseMatrix a(m.dofs(), m.dofs());
  a.setFromTriplets(t.begin(), t.end());
  return a;
}
}  // namespace

StructuralMatrices assembleStructuralMatrices(const StructureModel& m, double supportStiffness_N_m2,
                                              double supportAngle_deg) {
  StructuralMatrices s;
  s.dryMass_kg = assembleSparse(m, [](const BeamSection& e) { return elementMass(e, false); });
  s.dryMass_kg += nodalDiagonal(m, [&m](int i) {
    Vector6 d = Vector6::Zero();
    for (const NodalMass& nm : m.nodalMasses)
      if (nm.node == i) {
        d(kX) += nm.mass_kg;
        d(kY) += nm.mass_kg;
        d(kZ) += nm.mass_kg;
        d(kPhi) += nm.polarInertia_kg_m2;
      }
    return d;
  });
  s.addedMass_kg = assembleSparse(m, [](const BeamSection& e) { return elementAddedMass(e); });
  s.stiffness_N_m = assembleSparse(m, [](const BeamSection& e) { return elementStiffness(e); });
  s.geometricStiffness_N_m = assembleSparse(
      m, [](const BeamSection& e) { return elementGeometricStiffness(e, e.axialForce_N); });
  const double a = supportAngle_deg * kPi / 180.0;
  const double kyy =
      a > 0 ? supportStiffness_N_m2 * (a + std::sin(a)) / (2 * a) : supportStiffness_N_m2;
  const double kxx = a > 0 ? supportStiffness_N_m2 * (a - std::sin(a)) / (2 * a) : 0.0;
  s.supportStiffness_N_m = nodalDiagonal(m, [&](int i) {
    Vector6 d = Vector6::Zero();
    const double l = m.nodeTributaryLength_m(i);
    d(kX) = kxx * l;
    d(kY) = kyy * l;
    return d;
  });
  return s;
}

SparseMatrix assembleGeometricStiffnessPerUnitTension(const StructureModel& m) {
  return assembleSparse(m, [](const BeamSection& e) { return elementGeometricStiffness(e, 1.0); });
}

std::vector<int> constrainedDofs(const StructureModel& m) {
  std::vector<int> out;
  for (const DofConstraint& c : m.constraints) {
    if (c.kind == DofConstraint::Kind::PrescribedSpin &&
        m.drive.mode == DriveMode::PrescribedTorque)
      continue;
    out.push_back(6 * c.node + c.dof);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

Eigen::VectorXd lumpedMass(const StructureModel& m) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(m.dofs());
  for (int e = 0; e < m.nodes - 1; ++e) d.segment<12>(6 * e) += elementLumpedMass(m.elements[e]);
  for (const NodalMass& nm : m.nodalMasses) {
    d(6 * nm.node + kX) += nm.mass_kg;
    d(6 * nm.node + kY) += nm.mass_kg;
    d(6 * nm.node + kZ) += nm.mass_kg;
    d(6 * nm.node + kPhi) += nm.polarInertia_kg_m2;
  }
  return d;
}

}  // namespace annulus::structure
