#pragma once
// The chain's tangent system: block-tridiagonal with 6x6 blocks (element matrices couple only
// neighbouring nodes; nodal contact, friction and gyroscopic tangents are block-diagonal).
// The recursive O(N) solve is the block Thomas algorithm: a forward sweep from the driven end
// (node 0, the top drive) eliminating each node into the next, then back substitution from the
// bit. It is the implicit counterpart of the paper's forward/backward recursions (docs/physics.md
// sec. 2). The blocks may be non-symmetric (friction), so each pivot block uses a partial-pivot LU.
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <vector>

#include "annulus/structure/beam_element.hpp"

namespace annulus::structure {

struct BlockTridiagonal {
  std::vector<Matrix6> diag;   // (i, i)
  std::vector<Matrix6> upper;  // (i, i+1)
  std::vector<Matrix6> lower;  // (i+1, i)

  explicit BlockTridiagonal(int nodes = 0);
  int nodes() const { return static_cast<int>(diag.size()); }
  void setZero();
  // Adds s * (element matrix of element e) into blocks (e, e), (e, e+1), (e+1, e), (e+1, e+1).
  void addElement(int e, const Matrix12& k, double s = 1.0);
  // y = A x
  Eigen::VectorXd multiply(const Eigen::VectorXd& x) const;
  // Eliminates DOF `dof` (global index): zero row and column, unit diagonal. The matching
  // right-hand side entry must be set by the caller (the prescribed increment, here 0).
  void eliminateDof(int dof);
  // Same matrix as a general sparse matrix (for the sparse cross-check path).
  Eigen::SparseMatrix<double> toSparse() const;
};

// Forward elimination from node 0, kept so that several right-hand sides can be solved
// (the explicit stepper factors its mass once).
class BlockThomasSolver {
 public:
  // Throws std::runtime_error when a pivot block is singular.
  void factor(const BlockTridiagonal& a);
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

 private:
  std::vector<Matrix6> pivotInverse_;  // S_i^{-1}, S_i = D_i - L_{i-1} C_{i-1}
  std::vector<Matrix6> c_;             // C_i = S_i^{-1} U_i
  std::vector<Matrix6> lower_;         // L_{i-1}
};

// Inverse of a 6x6 block by Gauss-Jordan elimination with partial pivoting (fixed size, unrolled
// by the compiler: several times faster than the generic LU path for these small blocks).
// Returns false when a pivot is zero or not finite.
bool invert6(const Matrix6& a, Matrix6& inverse);

// One-shot recursive solve of A x = b.
Eigen::VectorXd solveRecursive(const BlockTridiagonal& a, const Eigen::VectorXd& b);

}  // namespace annulus::structure
