#include "annulus/structure/block_tridiagonal.hpp"

#include <cmath>
#include <stdexcept>

namespace annulus::structure {

BlockTridiagonal::BlockTridiagonal(int nodes)
    : diag(nodes, Matrix6::Zero()),
      upper(nodes > 0 ? nodes - 1 : 0, Matrix6::Zero()),
      lower(nodes > 0 ? nodes - 1 : 0, Matrix6::Zero()) {}

void BlockTridiagonal::setZero() {
  for (auto& b : diag) b.setZero();
  for (auto& b : upper) b.setZero();
  for (auto& b : lower) b.setZero();
}

void BlockTridiagonal::addElement(int e, const Matrix12& k, double s) {
  diag[e] += s * k.block<6, 6>(0, 0);
  diag[e + 1] += s * k.block<6, 6>(6, 6);
  upper[e] += s * k.block<6, 6>(0, 6);
  lower[e] += s * k.block<6, 6>(6, 0);
}

Eigen::VectorXd BlockTridiagonal::multiply(const Eigen::VectorXd& x) const {
  const int n = nodes();
  Eigen::VectorXd y(6 * n);
  for (int i = 0; i < n; ++i) {
    Vector6 yi = diag[i] * x.segment<6>(6 * i);
    if (i > 0) yi += lower[i - 1] * x.segment<6>(6 * (i - 1));
    if (i + 1 < n) yi += upper[i] * x.segment<6>(6 * (i + 1));
    y.segment<6>(6 * i) = yi;
  }
  return y;
}

void BlockTridiagonal::eliminateDof(int dof) {
  const int i = dof / 6, k = dof % 6;
  diag[i].row(k).setZero();
  diag[i].col(k).setZero();
  diag[i](k, k) = 1.0;
  if (i > 0) {
    lower[i - 1].row(k).setZero();  // row dof, columns of node i-1
    upper[i - 1].col(k).setZero();  // column dof, rows of node i-1
  }
  if (i + 1 < nodes()) {
    upper[i].row(k).setZero();
    lower[i].col(k).setZero();
  }
}

Eigen::SparseMatrix<double> BlockTridiagonal::toSparse() const {
  const int n = nodes();
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(static_cast<std::size_t>(36 * (3 * n)));
  auto put = [&t](const Matrix6& b, int r0, int c0) {
    for (int c = 0; c < 6; ++c)
      for (int r = 0; r < 6; ++r)
        if (b(r, c) != 0.0) t.emplace_back(r0 + r, c0 + c, b(r, c));
  };
  for (int i = 0; i < n; ++i) {
    put(diag[i], 6 * i, 6 * i);
    if (i + 1 < n) {
      put(upper[i], 6 * i, 6 * (i + 1));
      put(lower[i], 6 * (i + 1), 6 * i);
    }
  }
  Eigen::SparseMatrix<double> a(6 * n, 6 * n);
  a.setFromTriplets(t.begin(), t.end());
  return a;
}

bool invert6(const Matrix6& a, Matrix6& inverse) {
  Matrix6 m = a;
  inverse.setIdentity();
  for (int c = 0; c < 6; ++c) {
    int p = c;
    double best = std::abs(m(c, c));
    for (int r = c + 1; r < 6; ++r)
      if (std::abs(m(r, c)) > best) {
        best = std::abs(m(r, c));
        p = r;
      }
    if (!(best > 0.0) || !std::isfinite(best)) return false;
    if (p != c) {
      m.row(p).swap(m.row(c));
      inverse.row(p).swap(inverse.row(c));
    }
    const double invPivot = 1.0 / m(c, c);
    m.row(c) *= invPivot;
    inverse.row(c) *= invPivot;
    for (int r = 0; r < 6; ++r) {
      if (r == c) continue;
      const double f = m(r, c);
      if (f == 0.0) continue;
      m.row(r) -= f * m.row(c);
      inverse.row(r) -= f * inverse.row(c);
    }
  }
  return true;
}

void BlockThomasSolver::factor(const BlockTridiagonal& a) {
  const int n = a.nodes();
  pivotInverse_.resize(n);
  c_.resize(n > 0 ? n - 1 : 0);
  lower_ = a.lower;
  // Forward sweep from the driven end: S_0 = D_0; S_i = D_i - L_{i-1} S_{i-1}^{-1} U_{i-1}.
  Matrix6 s;
  for (int i = 0; i < n; ++i) {
    s = a.diag[i];
    if (i > 0) s.noalias() -= a.lower[i - 1] * c_[i - 1];
    if (!invert6(s, pivotInverse_[i]))
      throw std::runtime_error("block Thomas: singular pivot block at node " + std::to_string(i));
    if (i + 1 < n) c_[i].noalias() = pivotInverse_[i] * a.upper[i];
  }
}

Eigen::VectorXd BlockThomasSolver::solve(const Eigen::VectorXd& b) const {
  const int n = static_cast<int>(pivotInverse_.size());
  Eigen::VectorXd g(6 * n);
  // Forward: g_i = S_i^{-1} (b_i - L_{i-1} g_{i-1}).
  Vector6 r;
  for (int i = 0; i < n; ++i) {
    r = b.segment<6>(6 * i);
    if (i > 0) r.noalias() -= lower_[i - 1] * g.segment<6>(6 * (i - 1));
    g.segment<6>(6 * i).noalias() = pivotInverse_[i] * r;
  }
  // Backward from the bit: x_i = g_i - C_i x_{i+1}.
  for (int i = n - 2; i >= 0; --i)
    g.segment<6>(6 * i).noalias() -= c_[i] * g.segment<6>(6 * (i + 1));
  return g;
}

Eigen::VectorXd solveRecursive(const BlockTridiagonal& a, const Eigen::VectorXd& b) {
  BlockThomasSolver s;
  s.factor(a);
  return s.solve(b);
}

}  // namespace annulus::structure
