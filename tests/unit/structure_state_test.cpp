// The structure solver's State (Model/Data split): restoring a snapshot and advancing gives the
// same bits as the advance from that snapshot did, step control (the impact hold) included.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {
namespace {

bool sameBits(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         std::equal(a.data(), a.data() + a.size(), b.data(),
                    [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; });
}

// The dry 20 m benchmark string, thrown from the hole axis at the wall: its impacts go through
// the impact control, which shortens the substep and holds it over each contact.
StructureSolver benchmarkString() {
  Scenario s =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  s.fluid.reset();
  s.string.elements = 20;
  StructureSolver solver(structureModelFromScenario(s, derive(s)), solverOptionsFromScenario(s));
  Eigen::VectorXd q = solver.positions(), v = Eigen::VectorXd::Zero(q.size());
  for (int i = 0; i < solver.model().nodes; ++i) {
    q(6 * i + kX) = q(6 * i + kY) = 0.0;
    v(6 * i + kY) = -0.3;
  }
  solver.setState(0.0, q, v);
  solver.resetEnergyAudit();
  return solver;
}

TEST(StructureState, RestoreThenAdvanceRepeatsTheAdvanceBitForBit) {
  StructureSolver solver = benchmarkString();
  const double dt_s = 5e-4;
  long long repeatedWithImpact = 0;
  for (int k = 0; k < 200; ++k) {
    const StructureSolver::State start = solver.snapshot();
    const long long impacts0 = solver.statistics().impactRejections;
    solver.advance(dt_s);
    const StructureSolver::State first = solver.snapshot();
    const bool impact = solver.statistics().impactRejections > impacts0;
    solver.restore(start);
    solver.advance(dt_s);
    const StructureSolver::State second = solver.snapshot();
    ASSERT_TRUE(sameBits(first.q, second.q)) << "step " << k << " at t = " << first.t_s << " s";
    ASSERT_TRUE(sameBits(first.v, second.v)) << "step " << k;
    ASSERT_TRUE(sameBits(first.a, second.a)) << "step " << k;
    ASSERT_EQ(std::memcmp(&first.substep_s, &second.substep_s, sizeof(double)), 0) << "step " << k;
    ASSERT_EQ(first.impactHoldUntil_s, second.impactHoldUntil_s) << "step " << k;
    ASSERT_EQ(first.audit.drive_J, second.audit.drive_J) << "step " << k;
    if (impact) ++repeatedWithImpact;
  }
  // The check means something only if some repeated steps went through the impact control.
  EXPECT_GT(repeatedWithImpact, 0);
}

}  // namespace
}  // namespace annulus::structure
