// Two strips (or two calibration runs) factorise their PPEs on two threads of one process at the
// same time. CHOLMOD's supernodal factorisation calls the BLAS, and a BLAS that is not safe to
// call from concurrent threads (Debian's serial OpenBLAS has no locks: two threads can be handed
// the same packing buffer) corrupts factors now and then: seen in CI as a one-in-many "matrix not
// positive definite" and runs that no longer gave the serial figures exactly. Each thread must get
// the single-threaded solution bit for bit, every time.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <iostream>
#include <random>
#include <thread>
#include <vector>

#include "fluid/ppe.hpp"
#include "ppe_test_cloud.hpp"

namespace {

using annulus::fluid::PressureSolver;
using annulus::fluid::PressureSystem;
using annulus::test::Cloud;

// Systems large enough that CHOLMOD's supernodes go to the BLAS.
PressureSystem lattice(int nx, int ny, unsigned seed) {
  Cloud cloud(nx, ny);
  cloud.rng.seed(seed);
  return cloud.next(0.2, -1, 3 * nx);
}

TEST(FluidPpeThreads, ConcurrentFactorisationsOnTwoThreadsGiveTheSerialSolutionBitForBit) {
  const PressureSystem systems[2] = {lattice(90, 30, 1), lattice(80, 34, 2)};
  // Scaling the values keeps the pattern: every call below is a numeric factorisation. The
  // references are solved on this thread alone, one per system and scale.
  auto scaled = [&](int k, int i) {
    PressureSystem s = systems[k];
    const double scale = 1.0 + (i % 2);
    s.matrix *= scale;
    s.rhs *= scale;
    return s;
  };
  Eigen::VectorXd reference[2][2];
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 2; ++i) {
      PressureSolver solver;
      solver.setFactorisation(PressureSolver::Factorisation::Supernodal);  // the BLAS path
      PressureSystem s = scaled(k, i);
      const auto info = solver.solve(s, PressureSolver::Kind::Cholmod, 1e-12, 10);
      ASSERT_EQ(info.iterations, 1) << "CHOLMOD, not the CG fallback";
      ASSERT_LT(info.relativeResidual, 1e-12);
      reference[k][i] = s.solution;
    }
  constexpr int kSolves = 80;
  std::atomic<int> mismatches[2] = {0, 0};
  std::atomic<int> fallbacks[2] = {0, 0};
  auto work = [&](int k) {
    PressureSolver solver;
    solver.setFactorisation(PressureSolver::Factorisation::Supernodal);
    for (int i = 0; i < kSolves; ++i) {
      PressureSystem s = scaled(k, i);
      const auto info = solver.solve(s, PressureSolver::Kind::Cholmod, 1e-12, 10);
      if (info.iterations != 1 || info.directRejected || !info.supernodal) ++fallbacks[k];
      if (s.solution != reference[k][i % 2]) ++mismatches[k];
    }
  };
  std::cout << "BLAS calls serialised: " << (PressureSolver::blasCallsSerialised() ? "yes" : "no")
            << "\n";
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (int k = 0; k < 2; ++k) {
    EXPECT_EQ(fallbacks[k].load(), 0) << "thread " << k << ": factorisations that failed";
    EXPECT_EQ(mismatches[k].load(), 0)
        << "thread " << k << ": solutions that differ from the serial one";
  }
}

}  // namespace
