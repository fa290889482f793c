// `annulus fluid-case segment-3d` end to end: the strip beside the 3-D periodic segment, with the
// scenario's annulus, fluid and spin, and its bad-input errors (exit 2, the field named).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_helpers.hpp"

namespace {
std::string cli() { return std::string(ANNULUS_CLI) + " fluid-case segment-3d "; }
}  // namespace

TEST(FluidCaseCli, SegmentCheckTakesTheScenariosAnnulusFluidAndSpin) {
  int rc = -1;
  const std::string scenario =
      std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml";
  // Two steps at 0.6 mm (8 slices, ~35k particles): the set-up is what is checked here.
  const std::string out =
      annulus::test::runShell("(OMP_NUM_THREADS=1 " + cli() + "--scenario " + scenario +
                                  " --spacing 0.0006 --end-time 1e-4 2>/dev/null)",
                              &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_DOUBLE_EQ(j["inner_radius_m"].get<double>(), 0.0355);
  EXPECT_DOUBLE_EQ(j["outer_radius_m"].get<double>(), 0.038);
  EXPECT_NEAR(j["omega_rad_s"].get<double>(), 600 * 2 * M_PI / 60, 1e-9);
  EXPECT_NEAR(j["axial_length_m"].get<double>(), 0.005, 1e-12);  // one Taylor cell pair, 2 gaps
  // 50 L/min up the annulus (-z, as the coupled strips).
  EXPECT_NEAR(j["axial_flow_rate_m3_s"].get<double>(), -50e-3 / 60, 1e-12);
  // The benchmark's regime (water, 600 rpm): Ta = omega^2 R2 c^3 / nu^2 = 2.19e6, far above onset.
  EXPECT_NEAR(j["taylor_number"].get<double>(), 2.19e6, 0.01e6);
  EXPECT_TRUE(j["taylor_vortices_expected"].get<bool>());
  EXPECT_GT(j["segment_3d"]["fluid_particles"].get<int>(),
            7 * j["strip_2_5d"]["fluid_particles"].get<int>());
  EXPECT_GE(j["strip_2_5d"]["steps"].get<int>(), 1);
  EXPECT_TRUE(std::isfinite(j["segment_3d"]["torque_Nm_m"].get<double>()));
}

TEST(FluidCaseCli, SegmentCheckBadInputNamesTheField) {
  int rc = -1;
  std::string out = annulus::test::runShell(cli() + "--axial-length 0.001", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("segment.axial_length_m"), std::string::npos) << out;
  out = annulus::test::runShell(cli() + "--eccentricity 1.5", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--eccentricity"), std::string::npos) << out;
  out = annulus::test::runShell(cli() + "--scenario /nonexistent.yaml", &rc);
  EXPECT_EQ(rc, 2) << out;
}
