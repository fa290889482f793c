#pragma once
// Test systems for the PPE solver (tests/unit/fluid_ppe_*_test.cpp).
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fluid/ppe.hpp"

namespace annulus::test {

using fluid::PressureSystem;

// A PPE-like system over an nx x ny lattice whose points wander (each call moves every point by
// up to `step` spacings, like particles over one MPS step): graph Laplacian of the pairs closer
// than 2.1 spacings (weights re/r - 1) plus a small diagonal shift (the Dirichlet rows' share).
// The moves change which pairs exist, so the pattern changes from one call to the next.
struct Cloud {
  Cloud(int nx, int ny) {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        x.push_back(i);
        y.push_back(j);
      }
  }
  std::vector<double> x, y;
  std::mt19937 rng{7};

  // window > 0: pairs only among points at most `window` apart in index (rows of the lattice), so
  // that large clouds build in linear time; 0: every pair.
  PressureSystem next(double step, int drop = -1, int window = 0) {
    std::uniform_real_distribution<double> u(-step, step);
    for (std::size_t a = 0; a < x.size(); ++a) {
      x[a] += u(rng);
      y[a] += u(rng);
    }
    std::vector<int> particle;
    for (int a = 0; a < static_cast<int>(x.size()); ++a)
      if (a != drop) particle.push_back(a);
    const int n = static_cast<int>(particle.size());
    std::vector<Eigen::Triplet<double>> t;
    std::vector<double> diag(static_cast<std::size_t>(n), 1e-3);
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < (window > 0 ? std::min(n, a + window) : n); ++b) {
        const int pa = particle[a], pb = particle[b];
        const double r = std::hypot(x[pa] - x[pb], y[pa] - y[pb]);
        if (r >= 2.1) continue;
        const double w = 2.1 / r - 1.0;
        t.emplace_back(a, b, -w);
        t.emplace_back(b, a, -w);
        diag[a] += w;
        diag[b] += w;
      }
    for (int a = 0; a < n; ++a) t.emplace_back(a, a, diag[a]);
    PressureSystem s;
    s.matrix.resize(n, n);
    s.matrix.setFromTriplets(t.begin(), t.end());
    s.matrix.makeCompressed();
    s.rhs = Eigen::VectorXd::Zero(n);
    for (int a = 0; a < n; ++a)
      s.rhs[a] = std::sin(0.3 * x[particle[a]]) * std::cos(0.2 * y[particle[a]]);
    s.guess = Eigen::VectorXd::Zero(n);
    s.particleOf = particle;
    return s;
  }
};

}  // namespace annulus::test
