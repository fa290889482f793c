#include "annulus/structure/modal.hpp"

#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>

#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "annulus/structure/assembly.hpp"

namespace annulus::structure {

const char* toString(ModeKind k) {
  switch (k) {
    case ModeKind::Lateral:
      return "lateral";
    case ModeKind::Torsional:
      return "torsional";
    case ModeKind::Axial:
      return "axial";
  }
  return "lateral";
}

namespace {

// y = (A - sigma B)^{-1} x with one sparse LDL^T factorisation (Spectra's shift-invert operator
// concept: rows, cols, set_shift, perform_op).
class ShiftInvertLdlt {
 public:
  using Scalar = double;
  ShiftInvertLdlt(const SparseMatrix& a, const SparseMatrix& b) : a_(a), b_(b) {}
  Eigen::Index rows() const { return a_.rows(); }
  Eigen::Index cols() const { return a_.cols(); }
  void set_shift(double sigma) {
    ldlt_.compute(SparseMatrix(a_ - sigma * b_));
    if (ldlt_.info() != Eigen::Success)
      throw std::runtime_error("modal: LDL^T of K - sigma M failed");
  }
  void perform_op(const double* xIn, double* yOut) const {
    Eigen::Map<const Eigen::VectorXd> x(xIn, a_.rows());
    Eigen::Map<Eigen::VectorXd> y(yOut, a_.rows());
    y = ldlt_.solve(x);
  }

 private:
  const SparseMatrix& a_;
  const SparseMatrix& b_;
  Eigen::SimplicialLDLT<SparseMatrix> ldlt_;
};

SparseMatrix restrict(const SparseMatrix& a, const std::vector<int>& freeIndex, int nFree) {
  std::vector<Eigen::Triplet<double>> t;
  for (int k = 0; k < a.outerSize(); ++k)
    for (SparseMatrix::InnerIterator it(a, k); it; ++it) {
      const int r = freeIndex[it.row()], c = freeIndex[it.col()];
      if (r >= 0 && c >= 0) t.emplace_back(r, c, it.value());
    }
  SparseMatrix out(nFree, nFree);
  out.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace

std::vector<Mode> computeModes(const StructureModel& m, const ModalOptions& o) {
  const StructuralMatrices mats =
      assembleStructuralMatrices(m, o.supportStiffness_N_m2, o.supportAngle_deg);
  SparseMatrix kFull = mats.stiffness_N_m + mats.supportStiffness_N_m;
  if (o.includeGeometricStiffness) kFull += mats.geometricStiffness_N_m;
  SparseMatrix mFull = mats.dryMass_kg;
  if (o.includeAddedMass) mFull += mats.addedMass_kg;

  const std::vector<int> fixed = constrainedDofs(m);
  std::vector<int> freeIndex(m.dofs(), -1);
  int nFree = 0;
  for (int j = 0; j < m.dofs(); ++j)
    if (!std::binary_search(fixed.begin(), fixed.end(), j)) freeIndex[j] = nFree++;
  const SparseMatrix k = restrict(kFull, freeIndex, nFree);
  const SparseMatrix mm = restrict(mFull, freeIndex, nFree);

  const int nev = std::min(o.modes, nFree - 2);
  if (nev < 1) return {};
  const int ncv = std::min(nFree, std::max(2 * nev + 1, nev + 20));
  ShiftInvertLdlt op(k, mm);
  Spectra::SparseSymMatProd<double> bop(mm);
  Spectra::SymGEigsShiftSolver<ShiftInvertLdlt, Spectra::SparseSymMatProd<double>,
                               Spectra::GEigsMode::ShiftInvert>
      solver(op, bop, nev, ncv, o.shift_rad2_s2);
  solver.init();
  solver.compute(Spectra::SortRule::LargestMagn, 2000, 1e-12);
  if (solver.info() != Spectra::CompInfo::Successful)
    throw std::runtime_error("modal: Spectra shift-invert did not converge");
  const Eigen::VectorXd lambda = solver.eigenvalues();
  const Eigen::MatrixXd vecs = solver.eigenvectors();

  std::vector<Mode> modes;
  for (Eigen::Index c = 0; c < lambda.size(); ++c) {
    Mode md;
    md.eigenvalue_rad2_s2 = lambda(c);
    md.frequency_Hz = (lambda(c) >= 0 ? 1.0 : -1.0) * std::sqrt(std::abs(lambda(c))) / (2 * kPi);
    Eigen::VectorXd x = vecs.col(c);
    const Eigen::VectorXd mx = mm * x;
    const double norm = x.dot(mx);
    if (norm > 0) x /= std::sqrt(norm);
    md.shape = Eigen::VectorXd::Zero(m.dofs());
    double e[3] = {0, 0, 0};  // lateral, torsional, axial
    const Eigen::VectorXd mxn = mm * x;
    for (int j = 0; j < m.dofs(); ++j) {
      const int f = freeIndex[j];
      if (f < 0) continue;
      md.shape(j) = x(f);
      const int dof = j % 6;
      const double part = x(f) * mxn(f);
      if (dof == kZ)
        e[2] += part;
      else if (dof == kPhi)
        e[1] += part;
      else
        e[0] += part;
    }
    const double total = std::max(e[0] + e[1] + e[2], 1e-300);
    md.lateralFraction = e[0] / total;
    md.torsionalFraction = e[1] / total;
    md.axialFraction = e[2] / total;
    md.kind =
        md.lateralFraction >= std::max(md.torsionalFraction, md.axialFraction)
            ? ModeKind::Lateral
            : (md.torsionalFraction >= md.axialFraction ? ModeKind::Torsional : ModeKind::Axial);
    modes.push_back(std::move(md));
  }
  std::sort(modes.begin(), modes.end(), [](const Mode& a, const Mode& b) {
    return a.eigenvalue_rad2_s2 < b.eigenvalue_rad2_s2;
  });
  return modes;
}

}  // namespace annulus::structure
