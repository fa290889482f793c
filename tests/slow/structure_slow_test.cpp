// Long structure runs (label slow, CI skips them): the equal-accuracy comparison behind the
// benchmark, at the study's resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {
namespace {

struct Means {
  double friction_Nm = 0, drive_Nm = 0;
};

Means run(Integrator integrator, double dt_s, double endTime_s) {
  Scenario s =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  s.fluid.reset();
  SolverOptions o = solverOptionsFromScenario(s);
  o.integrator = integrator;
  StructureSolver solver(structureModelFromScenario(s, derive(s)), o);
  EXPECT_TRUE(solver.settleStatic());
  const double out = 1e-3;
  const int sub = integrator == Integrator::ExplicitCentralDifference
                      ? 1
                      : std::max(1, int(std::ceil(out / dt_s - 1e-9)));
  Means m;
  long long n = 0;
  while (solver.time_s() < endTime_s - 1e-9) {
    for (int k = 0; k < sub; ++k) solver.advance(out / sub);
    if (solver.time_s() < 0.5 * endTime_s) continue;
    m.friction_Nm += solver.frictionTorque_Nm();
    m.drive_Nm += solver.driveTorque_Nm();
    ++n;
  }
  m.friction_Nm /= n;
  m.drive_Nm /= n;
  return m;
}

// 20 m dry string, 200 elements, 600 rpm, 1 s: the explicit central-difference run (every wall
// contact period resolved, step set by stability) is the reference; the recursive implicit run
// with a 250 us step must give the same mean friction and drive torque over the second half to
// 0.5 %. This is the "equal accuracy" used for the benchmark's wall-time comparison.
TEST(StructureSlow, ImplicitAt250usMatchesExplicitMeanTorques) {
  const Means ex = run(Integrator::ExplicitCentralDifference, 0, 1.0);
  const Means im = run(Integrator::GeneralizedAlpha, 250e-6, 1.0);
  const double tolerance = 0.005;  // 0.5 %
  EXPECT_LT(std::abs(im.friction_Nm - ex.friction_Nm) / ex.friction_Nm, tolerance);
  EXPECT_LT(std::abs(im.drive_Nm - ex.drive_Nm) / ex.drive_Nm, tolerance);
  std::printf(
      "[measured] explicit: friction %.4f drive %.4f N m; implicit 250 us: friction %.4f drive "
      "%.4f N m\n",
      ex.friction_Nm, ex.drive_Nm, im.friction_Nm, im.drive_Nm);
}

// The free-ends sliding case at the study's 200 elements (CI runs it at 40).
TEST(StructureSlow, DryHorizontalFreeEndsSlidingTorque200Elements) {
  Scenario s =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  s.fluid.reset();
  s.operation.feedForce_N = 0;
  s.operation.rotarySpeed_rpm = 60;
  s.boundary.topLateral = LateralSupport::Free;
  s.boundary.bitLateral = LateralSupport::Free;
  const DerivedQuantities d = derive(s);
  StructureSolver solver(structureModelFromScenario(s, d), solverOptionsFromScenario(s));
  ASSERT_TRUE(solver.settleStatic());
  double torque = 0;
  int n = 0;
  while (solver.time_s() < 1.0 - 1e-9) {
    solver.advance(1e-3);
    if (solver.time_s() >= 0.7) {
      torque += solver.frictionTorque_Nm();
      ++n;
    }
  }
  torque /= n;
  EXPECT_LT(std::abs(torque - d.slidingSoftStringTorque_Nm) / d.slidingSoftStringTorque_Nm,
            0.03);  // 3 %
  std::printf("[measured] 200 elements, free ends: %.4f N m vs %.4f N m\n", torque,
              d.slidingSoftStringTorque_Nm);
}

}  // namespace
}  // namespace annulus::structure
