#pragma once
// General sparse path: LU of an assembled (possibly non-symmetric: friction) matrix with
// SuiteSparse UMFPACK. Used to cross-check the recursive chain solve to round-off and for
// assemblies that are not chains.
#include <Eigen/Sparse>
#include <memory>

namespace annulus::structure {

class SparseLuSolver {
 public:
  SparseLuSolver();
  ~SparseLuSolver();
  SparseLuSolver(const SparseLuSolver&) = delete;
  SparseLuSolver& operator=(const SparseLuSolver&) = delete;
  // Symbolic analysis is reused while the pattern stays the same (same non-zero count).
  void factor(const Eigen::SparseMatrix<double>& a);  // throws std::runtime_error on failure
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

Eigen::VectorXd solveSparse(const Eigen::SparseMatrix<double>& a, const Eigen::VectorXd& b);

}  // namespace annulus::structure
