#pragma once
// Interface fixed-point acceleration for partitioned FSI (docs/design.md "Coupling"). The confined
// annulus puts an added mass of several pipe masses on the string, so the plain staggered
// exchange x_{k+1} = H(x_k) has a gain above one and diverges (Causin, Gerbeau & Nobile 2005);
// both schemes here converge it.
#include <Eigen/Dense>
#include <vector>

namespace annulus::core {
class BinaryWriter;
class BinaryReader;
}  // namespace annulus::core

namespace annulus::coupling {

// Aitken's dynamic under-relaxation (Kuettler & Wall 2008):
//   r_k = H(x_k) - x_k,  w_k = -w_{k-1} r_{k-1}.(r_k - r_{k-1}) / |r_k - r_{k-1}|^2,
//   x_{k+1} = x_k + w_k r_k.
class AitkenRelaxation {
 public:
  explicit AitkenRelaxation(double initialOmega = 0.5, double maxOmega = 1.0)
      : initialOmega_(initialOmega), maxOmega_(maxOmega) {}
  void reset();  // call at the start of each time step
  // Given the input x_k and the map's output H(x_k), returns x_{k+1}.
  Eigen::VectorXd update(const Eigen::VectorXd& x, const Eigen::VectorXd& hx);
  double omega() const { return omega_; }
  void save(core::BinaryWriter& out) const;  // a checkpoint of the history
  void load(core::BinaryReader& in);

 private:
  double initialOmega_, maxOmega_;
  double omega_ = 0.0;
  Eigen::VectorXd previousResidual_;
  bool hasPrevious_ = false;
};

// Interface quasi-Newton with inverse Jacobian from a least-squares fit of past iterations
// (IQN-ILS, Degroote et al. 2009). Columns are kept across time steps up to `reuseSteps`.
// filter > 0: before each fit the columns are taken newest first and one is left out when less
// than `filter` of its length is new against the newer ones kept (a QR filter, as Haelterman et
// al. 2016 describe): old columns that nearly repeat newer ones make the fit ill-conditioned and
// send the update astray, so more steps' columns can be kept. 0: every column.
class InterfaceQuasiNewton {
 public:
  explicit InterfaceQuasiNewton(double initialOmega = 0.1, int reuseSteps = 0, double filter = 0.0)
      : initialOmega_(initialOmega), reuseSteps_(reuseSteps), filter_(filter) {}
  void reset();  // start of a time step
  Eigen::VectorXd update(const Eigen::VectorXd& x, const Eigen::VectorXd& hx);
  void save(core::BinaryWriter& out) const;  // a checkpoint of the kept pairs
  void load(core::BinaryReader& in);

 private:
  static constexpr std::size_t kMaxColumns = 60;
  double initialOmega_;
  int reuseSteps_;
  double filter_;
  std::vector<Eigen::VectorXd> dR_, dH_;  // differences of residuals and of outputs
  std::vector<int> columnStep_;
  int step_ = 0;
  Eigen::VectorXd lastR_, lastH_;
  bool hasLast_ = false;
};

}  // namespace annulus::coupling
