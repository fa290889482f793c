// The study's 20 m benchmark, two-way coupled (label slow, CI skips it: ~16 min on one core).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "annulus/coupling/simulation.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus {
namespace {

// At the calibration preset (1 strip at 0.6 mm, 40 elements, 0.4 s) the pipe lies on the low
// side, climbs the wall and lifts off it at full rpm, where the strips' loads can run away and
// fail the structure's Newton solve. It must run
// through with every coupling step converged and no step cut, balance the string's energy over
// its averaging window to 1% of the drive work, and the fluid must take energy from the string,
// not give it.
TEST(CoupledSlow, PaperBenchmarkTwoWayAtTheCalibrationPresetRunsThroughAndBalancesEnergy) {
  const Scenario s = applyFidelity(
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml"),
      Fidelity::Calibration);
  SimulationOptions o;
  const nlohmann::json j = nlohmann::json::parse(runSimulation(s, o));
  const auto& c = j.at("coupling");
  const auto& e = j.at("energy_balance");
  std::printf(
      "[measured] 20 m benchmark two-way, calibration preset: %d steps, %.2f iterations per step, "
      "%d unconverged, %d cuts, max final residual %.3g; friction torque %.3f N m, contact force "
      "%.1f N, "
      "deviation %.2f deg; drive %.2f J, fluid %.3f J, residual %.3g of drive work; wall %.0f s "
      "(fluid %.0f s, structure %.1f s)\n",
      c.at("steps").get<int>(), c.at("mean_iterations_per_step").get<double>(),
      c.at("unconverged_steps").get<int>(), c.at("step_cuts").get<int>(),
      c.at("max_final_residual").get<double>(), j.at("friction_torque_Nm").at("mean").get<double>(),
      j.at("contact_force_N").at("mean").get<double>(),
      j.at("deviation_angle_deg").at("mean").get<double>(), e.at("drive_work_J").get<double>(),
      e.at("fluid_work_J").get<double>(), e.at("residual_fraction_of_drive_work").get<double>(),
      j.at("solver").at("wall_time_s").get<double>(), c.at("fluid_wall_time_s").get<double>(),
      c.at("structure_wall_time_s").get<double>());
  EXPECT_EQ(c.at("unconverged_steps").get<int>(), 0);
  EXPECT_EQ(c.at("step_cuts").get<int>(), 0);
  EXPECT_LE(c.at("max_final_residual").get<double>(), c.at("tolerance").get<double>());
  EXPECT_LT(std::abs(e.at("residual_fraction_of_drive_work").get<double>()), 0.01);
  EXPECT_LT(e.at("fluid_work_J").get<double>(), 0.0);
  // The string stays a string on the wall: no runaway energy or contact force.
  EXPECT_LT(j.at("kinetic_energy_J").at("max").get<double>(), 2000.0);
  EXPECT_LT(j.at("contact_force_N").at("max").get<double>(), 1e4);
}

}  // namespace
}  // namespace annulus
