#include "annulus/coupling/relaxation.hpp"

#include <algorithm>
#include <cmath>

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
  const Eigen::Index n = r.size(), m = static_cast<Eigen::Index>(dR_.size());
  Eigen::MatrixXd V(n, m), W(n, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    V.col(j) = dR_[j];
    W.col(j) = dH_[j];
  }
  // alpha = argmin |V alpha + r|; x_{k+1} = H(x_k) + W alpha (QR for stability).
  const Eigen::VectorXd alpha = V.colPivHouseholderQr().solve(-r);
  return hx + W * alpha;
}

}  // namespace annulus::coupling
