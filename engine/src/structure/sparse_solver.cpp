#include "annulus/structure/sparse_solver.hpp"

#include <Eigen/UmfPackSupport>
#include <stdexcept>

#include "core/blas_section.hpp"

namespace annulus::structure {

struct SparseLuSolver::Impl {
  // UMFPACK's solve reads the matrix arrays again: keep our own copy alive with the factors.
  Eigen::SparseMatrix<double> matrix;
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
  Eigen::Index nonZeros = -1;
};

SparseLuSolver::SparseLuSolver() : impl_(std::make_unique<Impl>()) {}
SparseLuSolver::~SparseLuSolver() = default;

void SparseLuSolver::factor(const Eigen::SparseMatrix<double>& input) {
  impl_->matrix = input;
  impl_->matrix.makeCompressed();
  const Eigen::SparseMatrix<double>& a = impl_->matrix;
  const core::BlasSection blas;  // UMFPACK's dense kernels are the BLAS's
  if (impl_->nonZeros != a.nonZeros()) {
    impl_->lu.analyzePattern(a);
    impl_->nonZeros = a.nonZeros();
  }
  impl_->lu.factorize(a);
  if (impl_->lu.info() != Eigen::Success) {
    // The pattern may have changed with the same count: redo the symbolic step once.
    impl_->lu.compute(a);
    if (impl_->lu.info() != Eigen::Success)
      throw std::runtime_error("UMFPACK factorisation failed");
  }
}

Eigen::VectorXd SparseLuSolver::solve(const Eigen::VectorXd& b) const {
  Eigen::VectorXd x;
  {
    const core::BlasSection blas;
    x = impl_->lu.solve(b);
  }
  if (impl_->lu.info() != Eigen::Success) throw std::runtime_error("UMFPACK solve failed");
  return x;
}

Eigen::VectorXd solveSparse(const Eigen::SparseMatrix<double>& a, const Eigen::VectorXd& b) {
  SparseLuSolver s;
  s.factor(a);
  return s.solve(b);
}

}  // namespace annulus::structure
