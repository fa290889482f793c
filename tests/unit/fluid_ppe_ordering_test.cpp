// The PPE's CHOLMOD path reuses its last fill-reducing order when the pattern changes but the
// unknowns are the same particles (PressureSolver::setOrderingReuse): the solution must be the
// fresh-AMD one to round-off, and a changed unknown set must get a fresh order.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>
#include <vector>

#include "fluid/ppe.hpp"
#include "ppe_test_cloud.hpp"

namespace {

using annulus::fluid::PressureSolver;
using annulus::fluid::PressureSystem;
using annulus::test::Cloud;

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
  PressureSystem fewer = cloud.next(0.1, /*drop=*/17);  // one particle left the PPE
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
