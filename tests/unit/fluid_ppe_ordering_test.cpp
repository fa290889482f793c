// The PPE's CHOLMOD path reuses its last fill-reducing order when the pattern changes but the
// unknowns are the same particles (PressureSolver::setOrderingReuse): the solution must be the
// fresh-AMD one to round-off, and a changed unknown set must get a fresh order.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "fluid/ppe.hpp"

namespace {

using annulus::fluid::PressureSolver;
using annulus::fluid::PressureSystem;
using annulus::fluid::SparseMatrix;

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

  PressureSystem next(double step, int drop = -1) {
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
      for (int b = a + 1; b < n; ++b) {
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
    for (int a = 0; a < n; ++a) s.rhs[a] = std::sin(0.3 * x[particle[a]]) * std::cos(0.2 * y[particle[a]]);
    s.guess = Eigen::VectorXd::Zero(n);
    s.particleOf = particle;
    return s;
  }
};

TEST(FluidPpeOrdering, ReusedOrderGivesTheFreshAmdSolutionToRoundOff) {
  PressureSolver reuse, fresh;
  reuse.setOrderingReuse(20, 10.0);  // the fill check is not what this test is about
  fresh.setOrderingReuse(0);
  Cloud cloud(40, 12);
  int reusedCount = 0;
  for (int k = 0; k < 6; ++k) {
    PressureSystem a = cloud.next(0.1);
    PressureSystem b = a;
    const auto ia = reuse.solve(a, PressureSolver::Kind::Cholmod, 1e-10, 100);
    const auto ib = fresh.solve(b, PressureSolver::Kind::Cholmod, 1e-10, 100);
    EXPECT_FALSE(ib.orderingReused);
    EXPECT_FALSE(ia.symbolicReused);  // the jitter changed the pattern
    reusedCount += ia.orderingReused ? 1 : 0;
    if (k == 0) {
      EXPECT_FALSE(ia.orderingReused);
    }
    EXPECT_LT(ia.relativeResidual, 1e-11);
    EXPECT_LT((a.solution - b.solution).norm(), 1e-10 * b.solution.norm()) << "call " << k;
  }
  EXPECT_EQ(reusedCount, 5);
}

TEST(FluidPpeOrdering, ChangedUnknownsOrTheReuseLimitGetAFreshOrder) {
  PressureSolver reuse;
  reuse.setOrderingReuse(2, 10.0);
  Cloud cloud(30, 10);
  std::vector<bool> reused;
  for (int k = 0; k < 4; ++k) {
    PressureSystem a = cloud.next(0.1);
    reused.push_back(reuse.solve(a, PressureSolver::Kind::Cholmod, 1e-10, 100).orderingReused);
  }
  EXPECT_EQ(reused, (std::vector<bool>{false, true, true, false}));  // at most 2 in a row
  PressureSystem again = cloud.next(0.1);
  EXPECT_TRUE(reuse.solve(again, PressureSolver::Kind::Cholmod, 1e-10, 100).orderingReused);
  PressureSystem fewer = cloud.next(0.1, /*drop=*/17);    // one particle left the PPE
  const auto info = reuse.solve(fewer, PressureSolver::Kind::Cholmod, 1e-10, 100);
  EXPECT_FALSE(info.orderingReused);
  EXPECT_LT(info.relativeResidual, 1e-11);
  // Large moves: the old order's fill grows past the limit and AMD comes back.
  PressureSolver guarded;
  guarded.setOrderingReuse(20, 1.25);
  Cloud shaken(30, 10);
  int fresh = 0;
  for (int k = 0; k < 6; ++k) {
    PressureSystem a = shaken.next(0.5);
    const auto i = guarded.solve(a, PressureSolver::Kind::Cholmod, 1e-10, 100);
    fresh += i.orderingReused ? 0 : 1;
    EXPECT_LT(i.relativeResidual, 1e-11);
  }
  EXPECT_GE(fresh, 2);  // the first call and at least one refused reuse
}

}  // namespace
