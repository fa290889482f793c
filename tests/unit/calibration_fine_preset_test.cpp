// The calibration_fine fidelity preset (the fine level of a multi-fidelity calibration,
// docs/multi-fidelity.md): the calibration preset at half its particle spacing, 0.3 mm = 8
// particles across the benchmark's 2.5 mm gap; everything else as the calibration preset.
#include <gtest/gtest.h>

#include "annulus/coupling/simulation.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus {
namespace {

const std::string kBenchmark =
    std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml";

TEST(CalibrationFinePreset, IsTheCalibrationPresetAtHalfItsSpacing) {
  const Scenario base = loadScenarioFile(kBenchmark);
  const Scenario coarse = applyFidelity(base, Fidelity::Calibration);
  const Scenario fine = applyFidelity(base, Fidelity::CalibrationFine);
  const double gap_m = 0.5 * (base.well.holeDiameter_m - base.string.outerDiameter_m);
  ASSERT_TRUE(fine.fluid && coarse.fluid);
  EXPECT_NEAR(fine.fluid->particleSpacing_m, 0.12 * gap_m, 1e-15);
  EXPECT_NEAR(fine.fluid->particleSpacing_m, 0.5 * coarse.fluid->particleSpacing_m, 1e-15);
  EXPECT_NEAR(fine.fluid->particleSpacing_m, 0.3e-3, 1e-12);  // the 2.5 mm gap of the benchmark
  EXPECT_EQ(fine.fluid->strips, coarse.fluid->strips);
  EXPECT_EQ(fine.string.elements, coarse.string.elements);
  EXPECT_EQ(fine.simulation.endTime_s, coarse.simulation.endTime_s);
  EXPECT_EQ(fine.simulation.averagingStart_s, coarse.simulation.averagingStart_s);
  EXPECT_STREQ(toString(Fidelity::CalibrationFine), "calibration_fine");
  EXPECT_EQ(rom::makeRunBackend("coupled:calibration_fine")->name(), "coupled:calibration_fine");
}

}  // namespace
}  // namespace annulus
