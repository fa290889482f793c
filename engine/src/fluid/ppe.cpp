#include "fluid/ppe.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/IterativeLinearSolvers>
#include <algorithm>
#include <stdexcept>

namespace annulus::fluid {

struct PressureSolver::Impl {
  Eigen::CholmodDecomposition<SparseMatrix, Eigen::Lower> cholmod;
  bool analysed = false;
  std::vector<int> lastOuter, lastInner;
};

PressureSolver::PressureSolver() : impl_(std::make_unique<Impl>()) {}
PressureSolver::~PressureSolver() = default;

namespace {
double residualOf(const SparseMatrix& a, const Eigen::VectorXd& x, const Eigen::VectorXd& b) {
  const double nb = b.norm();
  return nb > 0.0 ? (a * x - b).norm() / nb : (a * x).norm();
}

PressureSolveInfo solveCg(PressureSystem& s, double tolerance, int maxIterations) {
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
  cg.setTolerance(tolerance);
  cg.setMaxIterations(maxIterations);
  cg.compute(s.matrix);
  s.solution = cg.solveWithGuess(s.rhs, s.guess);
  PressureSolveInfo info;
  info.iterations = static_cast<int>(cg.iterations());
  info.relativeResidual = residualOf(s.matrix, s.solution, s.rhs);
  return info;
}
}  // namespace

PressureSolveInfo PressureSolver::solve(PressureSystem& s, Kind kind, double tolerance, int maxIterations) {
  if (s.matrix.rows() == 0) {
    s.solution.resize(0);
    return {};
  }
  if (kind == Kind::ConjugateGradient) return solveCg(s, tolerance, maxIterations);
  Impl& m = *impl_;
  const int n = static_cast<int>(s.matrix.cols());
  const int nnz = static_cast<int>(s.matrix.nonZeros());
  const int* outer = s.matrix.outerIndexPtr();
  const int* inner = s.matrix.innerIndexPtr();
  const bool same = m.analysed && static_cast<int>(m.lastOuter.size()) == n + 1 &&
                    static_cast<int>(m.lastInner.size()) == nnz && std::equal(outer, outer + n + 1, m.lastOuter.begin()) &&
                    std::equal(inner, inner + nnz, m.lastInner.begin());
  PressureSolveInfo info;
  if (!same) {
    m.cholmod.analyzePattern(s.matrix);
    m.lastOuter.assign(outer, outer + n + 1);
    m.lastInner.assign(inner, inner + nnz);
    m.analysed = true;
  }
  info.symbolicReused = same;
  m.cholmod.factorize(s.matrix);
  if (m.cholmod.info() != Eigen::Success) {
    // Not positive definite (an isolated block without a Dirichlet row): iterate instead.
    m.analysed = false;
    return solveCg(s, tolerance, maxIterations);
  }
  s.solution = m.cholmod.solve(s.rhs);
  info.iterations = 1;
  info.relativeResidual = residualOf(s.matrix, s.solution, s.rhs);
  return info;
}

}  // namespace annulus::fluid
