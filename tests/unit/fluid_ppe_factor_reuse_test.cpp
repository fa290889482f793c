// The PPE's CHOLMOD path keeps its last factor as a preconditioner while the unknowns are the same
// particles (PressureSolver::setFactorReuse): the answer must be the direct one to the stated
// tolerance, a changed unknown set or an aged factor must be factorised afresh.
#include <gtest/gtest.h>

#include <vector>

#include "fluid/ppe.hpp"
#include "ppe_test_cloud.hpp"

namespace {

using annulus::fluid::PressureSolver;
using annulus::fluid::PressureSystem;
using annulus::test::Cloud;

TEST(FluidPpeFactorReuse, OldFactorPreconditionedCgGivesTheDirectSolutionTo1e8) {
  PressureSolver reuse, direct;
  reuse.setFactorReuse(16, 6, 1e-10);
  Cloud cloud(40, 12);
  int reused = 0;
  Eigen::VectorXd last;
  for (int k = 0; k < 8; ++k) {
    PressureSystem a = cloud.next(0.02);  // random moves of a fiftieth of a spacing per call
    if (k > 0) a.guess = last;            // warm start, as the MPS step gives it: the last pressure
    PressureSystem b = a;
    const auto ia = reuse.solve(a, PressureSolver::Kind::Cholmod, 1e-10, 100);
    const auto ib = direct.solve(b, PressureSolver::Kind::Cholmod, 1e-10, 100);
    EXPECT_FALSE(ib.factorReused);
    if (k == 0) {
      EXPECT_FALSE(ia.factorReused);  // nothing to reuse yet
    }
    reused += ia.factorReused ? 1 : 0;
    if (ia.factorReused) {
      EXPECT_GE(ia.iterations, 1);
      EXPECT_LE(ia.iterations, 16);
    }
    EXPECT_LT(ia.relativeResidual, 1e-9) << "call " << k;
    EXPECT_LT((a.solution - b.solution).norm(), 1e-8 * b.solution.norm()) << "call " << k;
    last = a.solution;
  }
  EXPECT_GE(reused, 5);  // most calls reuse; an aged factor may be refreshed on the way
}

TEST(FluidPpeFactorReuse, ChangedUnknownsAndAgedFactorsAreFactorisedAfresh) {
  PressureSolver reuse;
  reuse.setFactorReuse(16, 6, 1e-10);
  Cloud cloud(30, 10);
  PressureSystem first = cloud.next(0.05);
  EXPECT_FALSE(reuse.solve(first, PressureSolver::Kind::Cholmod, 1e-10, 100).factorReused);
  PressureSystem second = cloud.next(0.05);
  EXPECT_TRUE(reuse.solve(second, PressureSolver::Kind::Cholmod, 1e-10, 100).factorReused);
  PressureSystem fewer = cloud.next(0.05, /*drop=*/17);  // one particle left the PPE
  const auto info = reuse.solve(fewer, PressureSolver::Kind::Cholmod, 1e-10, 100);
  EXPECT_FALSE(info.factorReused);
  EXPECT_LT(info.relativeResidual, 1e-11);
  // Moves of half a spacing per call: the old factor soon takes more than the refresh count (or
  // fails within the limit), and fresh factorisations come back, with the answer still right.
  PressureSolver shaken;
  shaken.setFactorReuse(16, 6, 1e-10);
  Cloud moving(30, 10);
  int fresh = 0;
  for (int k = 0; k < 8; ++k) {
    PressureSystem a = moving.next(0.5);
    const auto i = shaken.solve(a, PressureSolver::Kind::Cholmod, 1e-10, 100);
    fresh += i.factorReused ? 0 : 1;
    EXPECT_LT(i.relativeResidual, 1e-9) << "call " << k;
  }
  EXPECT_GE(fresh, 3);  // the first call and at least two refreshed factors
  // Off (the default of a bare solver): every system is factorised.
  PressureSolver off;
  Cloud still(30, 10);
  for (int k = 0; k < 3; ++k) {
    PressureSystem a = still.next(0.05);
    EXPECT_FALSE(off.solve(a, PressureSolver::Kind::Cholmod, 1e-10, 100).factorReused);
  }
}

}  // namespace
