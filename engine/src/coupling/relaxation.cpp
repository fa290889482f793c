#include "annulus/coupling/relaxation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace annulus::coupling {

void AitkenRelaxation::reset() {
  // Kuettler & Wall: start each step from the last step's factor (bounded), not from scratch.
  omega_ = hasPrevious_ ? std::clamp(omega_, -maxOmega_, maxOmega_) : initialOmega_;
  if (omega_ == 0.0) omega_ = initialOmega_;
  hasPrevious_ = false;
  previousResidual_.resize(0);
}

Eigen::VectorXd AitkenRelaxation::update(const Eigen::VectorXd& x, const Eigen::VectorXd& hx) {
  const Eigen::VectorXd r = hx - x;
  if (omega_ == 0.0) omega_ = initialOmega_;
  if (hasPrevious_ && previousResidual_.size() == r.size()) {
    const Eigen::VectorXd dr = r - previousResidual_;
    const double den = dr.squaredNorm();
    if (den > 0.0) omega_ = -omega_ * previousResidual_.dot(dr) / den;
    omega_ = std::clamp(omega_, -maxOmega_, maxOmega_);
    if (std::abs(omega_) < 1e-8) omega_ = 1e-8;
  }
  previousResidual_ = r;
  hasPrevious_ = true;
  return x + omega_ * r;
}

void InterfaceQuasiNewton::reset() {
  ++step_;
  hasLast_ = false;
  // Drop columns older than reuseSteps (0: only this step's columns).
  std::vector<Eigen::VectorXd> r, h;
  std::vector<int> s;
  for (std::size_t i = 0; i < dR_.size(); ++i) {
    if (step_ - columnStep_[i] <= reuseSteps_) {
      r.push_back(dR_[i]);
      h.push_back(dH_[i]);
      s.push_back(columnStep_[i]);
    }
  }
  dR_ = std::move(r);
  dH_ = std::move(h);
  columnStep_ = std::move(s);
}

Eigen::VectorXd InterfaceQuasiNewton::update(const Eigen::VectorXd& x, const Eigen::VectorXd& hx) {
  const Eigen::VectorXd r = hx - x;
  if (hasLast_ && lastR_.size() == r.size()) {
    dR_.push_back(r - lastR_);
    dH_.push_back(hx - lastH_);
    columnStep_.push_back(step_);
    // Oldest first out beyond kMaxColumns: the least-squares fit stays small and recent.
    if (dR_.size() > kMaxColumns) {
      dR_.erase(dR_.begin());
      dH_.erase(dH_.begin());
      columnStep_.erase(columnStep_.begin());
    }
  }
  lastR_ = r;
  lastH_ = hx;
  hasLast_ = true;
  if (dR_.empty()) return x + initialOmega_ * r;
  // The columns of the fit: all, oldest first; with the filter, newest first and only those with
  // enough of their own direction (modified Gram-Schmidt against the newer ones kept).
  std::vector<std::size_t> kept;
  std::vector<Eigen::VectorXd> basis;
  for (std::size_t j = 0; filter_ <= 0.0 && j < dR_.size(); ++j) kept.push_back(j);
  for (std::size_t j = dR_.size(); filter_ > 0.0 && j-- > 0;) {
    Eigen::VectorXd v = dR_[j];
    const double length = v.norm();
    for (const Eigen::VectorXd& q : basis) v -= q.dot(v) * q;
    const double fresh = v.norm();
    if (!(length > 0.0) || fresh < filter_ * length) continue;
    basis.push_back(v / fresh);
    kept.push_back(j);
  }
  if (kept.empty()) return x + initialOmega_ * r;
  const Eigen::Index n = r.size(), m = static_cast<Eigen::Index>(kept.size());
  Eigen::MatrixXd V(n, m), W(n, m);
  for (Eigen::Index c = 0; c < m; ++c) {
    V.col(c) = dR_[kept[static_cast<std::size_t>(c)]];
    W.col(c) = dH_[kept[static_cast<std::size_t>(c)]];
  }
  // alpha = argmin |V alpha + r|; x_{k+1} = H(x_k) + W alpha (QR for stability).
  const Eigen::VectorXd alpha = V.colPivHouseholderQr().solve(-r);
  return hx + W * alpha;
}

}  // namespace annulus::coupling
