#pragma once
// Pressure Poisson equation solve: CHOLMOD direct (with the symbolic analysis reused while the
// sparsity pattern is unchanged) or Jacobi-preconditioned conjugate gradients, warm-started.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace annulus::fluid {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct PressureSystem {
  SparseMatrix matrix;               // symmetric positive definite, both triangles stored
  Eigen::VectorXd rhs, guess, solution;
  std::vector<int> unknownOf;        // particle -> unknown (-1: Dirichlet or not in the PPE)
  std::vector<int> particleOf;       // unknown -> particle
};

struct PressureSolveInfo {
  int iterations = 0;
  double relativeResidual = 0.0;
  bool symbolicReused = false;
};

class PressureSolver {
 public:
  enum class Kind { Cholmod, ConjugateGradient };
  PressureSolver();
  ~PressureSolver();
  PressureSolveInfo solve(PressureSystem& system, Kind kind, double tolerance, int maxIterations);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace annulus::fluid
