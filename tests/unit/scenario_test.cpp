#include <gtest/gtest.h>

#include "annulus/geometry/derived.hpp"
#include "annulus/scenario/scenario.hpp"

using namespace annulus;

TEST(Scenario, LoadsPaperBenchmark) {
  const Scenario s = loadScenarioFile(ANNULUS_SOURCE_DIR "/models/scenarios/paper-benchmark.yaml");
  EXPECT_EQ(s.name, "paper-benchmark");
  ASSERT_TRUE(s.fluid.has_value());
  EXPECT_DOUBLE_EQ(s.fluid->flowRate_L_min, 50.0);
  EXPECT_EQ(s.string.elements, 200);
}
