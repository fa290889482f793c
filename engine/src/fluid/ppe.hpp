#pragma once
// Pressure Poisson equation solve: CHOLMOD direct (with the symbolic analysis reused while the
// sparsity pattern is unchanged) or Jacobi-preconditioned conjugate gradients, warm-started.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace annulus::core {
class BinaryWriter;
class BinaryReader;
}  // namespace annulus::core

namespace annulus::fluid {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;

struct PressureSystem {
  SparseMatrix matrix;  // symmetric positive definite, both triangles stored
  Eigen::VectorXd rhs, guess, solution;
  std::vector<int> unknownOf;   // particle -> unknown (-1: Dirichlet or not in the PPE)
  std::vector<int> particleOf;  // unknown -> particle
};

struct PressureSolveInfo {
  int iterations = 0;
  double relativeResidual = 0.0;
  bool symbolicReused = false;
  bool orderingReused = false;  // CHOLMOD: new pattern, analysed with the last fill-reducing order
  bool supernodal = false;      // CHOLMOD's factor was supernodal (BLAS), else simplicial
  bool directRejected = false;  // CHOLMOD's solution failed the residual check: CG answered
  bool factorReused = false;    // CHOLMOD: CG preconditioned with an earlier factor answered
};

class PressureSolver {
 public:
  enum class Kind { Cholmod, ConjugateGradient };
  // CHOLMOD's factor: Auto is CHOLMOD's own choice (supernodal, through the BLAS, when the factor
  // is dense enough: 40 flops per entry, or 100 with a BLAS that must take turns across threads,
  // see blasCallsSerialised; simplicial never calls the BLAS, so never waits for it).
  enum class Factorisation { Auto, Simplicial, Supernodal };
  PressureSolver();
  ~PressureSolver();
  PressureSolveInfo solve(PressureSystem& system, Kind kind, double tolerance, int maxIterations);
  // CHOLMOD: a system whose pattern changed but whose unknowns are the same particles is analysed
  // with the last fill-reducing order (no new AMD) up to this many times in a row, while the
  // factor stays within orderingFillLimit of the fill of a fresh order. 0: AMD every time.
  void setOrderingReuse(int maxReuse, double fillLimit = 1.25);
  // Whether this process's BLAS is one that is unsafe from concurrent threads (serial OpenBLAS),
  // so that CHOLMOD's factorisations and solves take turns (see ppe.cpp).
  static bool blasCallsSerialised();
  // CHOLMOD: while the unknowns are the same particles as at the last factorisation, solve by
  // conjugate gradients preconditioned with that factor (warm-started from the guess) to the
  // relative residual tolerance. The factor ages as the particles move: a system that takes more
  // than maxIterations is factorised afresh, and after one that took more than
  // refreshIterations the next is. maxIterations 0: factorise every system.
  void setFactorReuse(int maxIterations, int refreshIterations, double tolerance);
  void setFactorisation(Factorisation f);
  // The reuse caches (the last pattern and order, the factor-reuse counters and the matrix of the
  // kept factor), for a checkpoint. load() analyses the saved pattern with the saved order and
  // factorises the saved matrix again, so that the next solves decide and compute as the saved
  // solver's would have (CHOLMOD is deterministic for a given matrix and order).
  void save(core::BinaryWriter& out) const;
  void load(core::BinaryReader& in);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace annulus::fluid
