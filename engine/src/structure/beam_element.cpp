#include "annulus/structure/beam_element.hpp"

namespace annulus::structure {
namespace {

using Matrix4 = Eigen::Matrix4d;

// Scatters a 4x4 bending matrix of plane (w, dw/dz) into the 12x12 element matrix.
void addBending(Matrix12& out, const Matrix4& b, int wDof, int slopeDof) {
  const int idx[4] = {wDof, slopeDof, 6 + wDof, 6 + slopeDof};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out(idx[i], idx[j]) += b(i, j);
}

void addBar(Matrix12& out, double diag, double off, int dof) {
  out(dof, dof) += diag;
  out(6 + dof, 6 + dof) += diag;
  out(dof, 6 + dof) += off;
  out(6 + dof, dof) += off;
}

}  // namespace

Matrix12 elementStiffness(const BeamSection& e) {
  const double l = e.length_m;
  const double k = e.bendingStiffness_Nm2 / (l * l * l);
  Matrix4 b;
  b << 12, 6 * l, -12, 6 * l,               //
      6 * l, 4 * l * l, -6 * l, 2 * l * l,  //
      -12, -6 * l, 12, -6 * l,              //
      6 * l, 2 * l * l, -6 * l, 4 * l * l;
  b *= k;
  Matrix12 out = Matrix12::Zero();
  addBending(out, b, kX, kSlopeX);
  addBending(out, b, kY, kSlopeY);
  addBar(out, e.axialStiffness_N / l, -e.axialStiffness_N / l, kZ);
  addBar(out, e.torsionalStiffness_Nm2 / l, -e.torsionalStiffness_Nm2 / l, kPhi);
  return out;
}

namespace {
Matrix4 hermiteMass(double massPerLength_kg_m, double l) {
  Matrix4 b;
  b << 156, 22 * l, 54, -13 * l,              //
      22 * l, 4 * l * l, 13 * l, -3 * l * l,  //
      54, 13 * l, 156, -22 * l,               //
      -13 * l, -3 * l * l, -22 * l, 4 * l * l;
  return b * (massPerLength_kg_m * l / 420.0);
}
}  // namespace

Matrix12 elementMass(const BeamSection& e, bool includeAddedMass) {
  const double l = e.length_m;
  const double mLat =
      e.massPerLength_kg_m + (includeAddedMass ? e.lateralAddedMassPerLength_kg_m : 0.0);
  const Matrix4 b = hermiteMass(mLat, l);
  Matrix12 out = Matrix12::Zero();
  addBending(out, b, kX, kSlopeX);
  addBending(out, b, kY, kSlopeY);
  const double ma = e.massPerLength_kg_m * l / 6.0;
  addBar(out, 2 * ma, ma, kZ);
  const double mt = e.polarInertiaPerLength_kg_m * l / 6.0;
  addBar(out, 2 * mt, mt, kPhi);
  return out;
}

Matrix12 elementAddedMass(const BeamSection& e) {
  const Matrix4 b = hermiteMass(e.lateralAddedMassPerLength_kg_m, e.length_m);
  Matrix12 out = Matrix12::Zero();
  addBending(out, b, kX, kSlopeX);
  addBending(out, b, kY, kSlopeY);
  return out;
}

Matrix12 elementGeometricStiffness(const BeamSection& e, double axialForce_N) {
  const double l = e.length_m;
  Matrix4 b;
  b << 36, 3 * l, -36, 3 * l,            //
      3 * l, 4 * l * l, -3 * l, -l * l,  //
      -36, -3 * l, 36, -3 * l,           //
      3 * l, -l * l, -3 * l, 4 * l * l;
  b *= axialForce_N / (30.0 * l);
  Matrix12 out = Matrix12::Zero();
  addBending(out, b, kX, kSlopeX);
  addBending(out, b, kY, kSlopeY);
  return out;
}

Eigen::Matrix<double, 12, 1> elementLumpedMass(const BeamSection& e) {
  const double l = e.length_m;
  const double mLat = e.massPerLength_kg_m + e.lateralAddedMassPerLength_kg_m;
  Eigen::Matrix<double, 12, 1> out;
  for (int n = 0; n < 2; ++n) {
    out(6 * n + kX) = out(6 * n + kY) = 0.5 * mLat * l;
    out(6 * n + kZ) = 0.5 * e.massPerLength_kg_m * l;
    out(6 * n + kSlopeX) = out(6 * n + kSlopeY) = mLat * l * l * l / 78.0;
    out(6 * n + kPhi) = 0.5 * e.polarInertiaPerLength_kg_m * l;
  }
  return out;
}

}  // namespace annulus::structure
