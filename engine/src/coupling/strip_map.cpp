#include "annulus/coupling/strip_map.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/error.hpp"

namespace annulus::coupling {

StripMap::StripMap(double stringLength_m, int strips, std::vector<double> nodeZ_m)
    : nodeZ_(std::move(nodeZ_m)) {
  ProblemList pl;
  pl.requireRange("string.length_m", stringLength_m, 0, 1e5, "m", true);
  if (strips < 1) pl.add("fluid.strips", "value " + std::to_string(strips) + " must be >= 1");
  if (nodeZ_.size() < 2) pl.add("string.elements", "need at least two nodes");
  pl.throwIfAny();
  for (std::size_t i = 1; i < nodeZ_.size(); ++i)
    if (!(nodeZ_[i] > nodeZ_[i - 1]))
      throw InputError("nodes", "node positions must increase along the string");
  const double h = stringLength_m / strips;
  for (int k = 0; k < strips; ++k) stations_.push_back({(k + 0.5) * h, k * h, (k + 1) * h});

  // P_ki = (1/L_k) * integral over tributary k of N_i(z) dz, N_i the hat function of node i.
  std::vector<Eigen::Triplet<double>> t;
  lengths_.resize(strips);
  for (int k = 0; k < strips; ++k) {
    const StripStation& s = stations_[k];
    lengths_(k) = s.length_m();
    for (std::size_t e = 0; e + 1 < nodeZ_.size(); ++e) {
      const double a = std::max(nodeZ_[e], s.zBegin_m), b = std::min(nodeZ_[e + 1], s.zEnd_m);
      if (!(b > a)) continue;
      const double he = nodeZ_[e + 1] - nodeZ_[e];
      // Exact integrals of the linear shape functions of element e over [a, b].
      auto Nj = [&](double z) { return (z - nodeZ_[e]) / he; };  // node e+1
      const double intNj = 0.5 * (Nj(a) + Nj(b)) * (b - a);
      const double intNi = (b - a) - intNj;  // node e
      t.emplace_back(k, static_cast<int>(e), intNi / s.length_m());
      t.emplace_back(k, static_cast<int>(e + 1), intNj / s.length_m());
    }
  }
  P_.resize(strips, static_cast<int>(nodeZ_.size()));
  P_.setFromTriplets(t.begin(), t.end());
}

Eigen::VectorXd StripMap::toStrips(const Eigen::VectorXd& nodal) const { return P_ * nodal; }

Eigen::VectorXd StripMap::toNodes(const Eigen::VectorXd& q) const {
  return P_.transpose() * q.cwiseProduct(lengths_);
}

}  // namespace annulus::coupling
