#pragma once
// Strip theory along the string (docs/design.md "Fluid"/"Coupling"): K 2-D strips at stations, each
// covering a tributary length of the string. Loads and kinematics move between strips and beam
// nodes through one matrix P (K x nodes) built from the beam's linear shape functions:
//   strip kinematics  u_k = P u        (tributary average of the nodal field)
//   nodal loads       F   = P^T L q    (q: strip load per unit length, L: tributary lengths)
// so the total force is conserved and the power the fluid does on the string equals the power
// the strips see (F.v = sum_k q_k L_k u_k): what the fluid gives, the structure gets.
#include <Eigen/Sparse>
#include <vector>

namespace annulus::coupling {

struct StripStation {
  double z_m = 0.0;       // station (mid-tributary), from the top
  double zBegin_m = 0.0;  // tributary
  double zEnd_m = 0.0;
  double length_m() const { return zEnd_m - zBegin_m; }
};

class StripMap {
 public:
  // Uniform strips over [0, length]; nodes at the given axial positions (ascending, covering it).
  StripMap(double stringLength_m, int strips, std::vector<double> nodeZ_m);

  const std::vector<StripStation>& stations() const { return stations_; }
  int strips() const { return static_cast<int>(stations_.size()); }
  int nodes() const { return static_cast<int>(nodeZ_.size()); }

  Eigen::VectorXd toStrips(const Eigen::VectorXd& nodal) const;          // P u
  Eigen::VectorXd toNodes(const Eigen::VectorXd& perLengthLoads) const;  // P^T L q
  const Eigen::SparseMatrix<double>& matrix() const { return P_; }

 private:
  std::vector<StripStation> stations_;
  std::vector<double> nodeZ_;
  Eigen::SparseMatrix<double> P_;
  Eigen::VectorXd lengths_;
};

}  // namespace annulus::coupling
