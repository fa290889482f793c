// The recomputation cost model (annulus/coupling/run_cost.hpp) and the operating point's one
// table of admissible ranges (annulus/rom/operating_point.hpp).
#include "annulus/coupling/run_cost.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "annulus/coupling/simulation.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/scenario/scenario.hpp"
#include "support/test_helpers.hpp"

namespace {

using annulus::ProblemList;

std::vector<std::string> paths(const ProblemList& pl) {
  std::vector<std::string> out;
  for (const auto& p : pl.problems()) out.push_back(p.path);
  return out;
}

bool has(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

annulus::Scenario dry(double end_s) {
  return annulus::loadScenarioText(annulus::test::dryScenario(ANNULUS_SOURCE_DIR, end_s, 20),
                                   "dry");
}

}  // namespace

TEST(RunCost, AShortDryRunPasses) {
  ProblemList pl;
  annulus::checkRunCost(dry(0.5), pl);
  EXPECT_TRUE(pl.empty());
}

TEST(RunCost, TinyTimeStepAndOutputIntervalAreNamed) {
  annulus::Scenario s = dry(0.5);
  s.simulation.timeStep_s = 1e-12;
  s.simulation.outputInterval_s = 1e-9;
  ProblemList pl;
  annulus::checkRunCost(s, pl);
  const auto p = paths(pl);
  EXPECT_TRUE(has(p, "scenario.simulation.time_step_s"));
  EXPECT_TRUE(has(p, "scenario.simulation.output_interval_s"));
  // At the limits exactly: 2e6 steps and 1e4 rows pass.
  s.simulation.timeStep_s = 0.5 / 2e6;
  s.simulation.outputInterval_s = 0.5 / 1e4;
  ProblemList ok;
  annulus::checkRunCost(s, ok);
  EXPECT_TRUE(ok.empty()) << (ok.empty() ? "" : ok.problems().front().message);
}

TEST(RunCost, ElementsAndSimulatedTimeAreNamed) {
  annulus::Scenario s = dry(6.0);
  s.string.elements = 401;
  ProblemList pl;
  annulus::checkRunCost(s, pl);
  EXPECT_TRUE(has(paths(pl), "scenario.string.elements"));
  EXPECT_TRUE(has(paths(pl), "scenario.simulation.end_time_s"));
}

TEST(FidelityNames, ParseBesideToString) {
  for (auto f : {annulus::Fidelity::AsGiven, annulus::Fidelity::Calibration,
                 annulus::Fidelity::Standard, annulus::Fidelity::Fine})
    EXPECT_EQ(annulus::fidelityFromString(annulus::toString(f)), f);
  EXPECT_FALSE(annulus::fidelityFromString("coarse"));
  EXPECT_EQ(annulus::fluidCouplingFromString("added-mass"), annulus::FluidCoupling::AddedMassOnly);
  EXPECT_FALSE(annulus::fluidCouplingFromString("one-way"));
}

TEST(OperatingPointTable, LowerBoundsRefuseWhatTheModelCannotHonour) {
  annulus::OperatingPoint p;
  p.kinematicViscosity_m2_s = 1e-200;
  p.density_kg_m3 = 1e-300;
  p.formationModulus_Pa = 1e-300;
  ProblemList pl;
  annulus::rom::checkOperatingPoint(p, "point.", pl);
  const auto v = paths(pl);
  EXPECT_TRUE(has(v, "point.kinematic_viscosity_m2_s"));
  EXPECT_TRUE(has(v, "point.density_kg_m3"));
  EXPECT_TRUE(has(v, "point.formation_modulus_Pa"));
  // The defaults (which the proto documents) are admissible.
  ProblemList none;
  annulus::rom::checkOperatingPoint(annulus::OperatingPoint{}, "", none);
  EXPECT_TRUE(none.empty());
  EXPECT_EQ(annulus::rom::describeRange(annulus::rom::operatingPointFields().front()),
            "[0, 10000] rpm");
}
