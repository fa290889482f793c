// What the strips miss, above the Taylor-vortex onset (label slow, ~15 min on one core): the
// small annulus of tests/verification/fluid_segment_check_test.cpp (R2 5 mm, R1 7.5 mm, 0.5 mm
// spacing, 5 particles across the gap) in a fluid of nu 1e-4 m2/s spun to Ta 1e4 (Re 141), for
// 0.25 s (4 viscous times c^2/nu), averaged over the last 0.1 s. Measured at commit a561bee
// (docs/known-limits.md, "What the strips miss"): the strip gives laminar Couette to 0.14 %, the
// 3-D segment 3.4 % less torque, and the segment's axial velocity stays at 1.3e-3 of the wall
// speed, the level of its 1e-3 seed noise: no Taylor cells at this resolution. This test holds
// those findings; a 3-D MPS that resolves the cells (axial velocities near a tenth of the wall
// speed, torque well above laminar) fails it, and the README's reading must then change with it.
#include <gtest/gtest.h>

#include <cmath>

#include "annulus/fluid/segment_check.hpp"

using namespace annulus::fluid;

TEST(SegmentCheckSlow, AboveTaylorOnsetTheSegmentGrowsNoCellsAtStripResolution) {
  SegmentCheckCase c;
  c.rheology = Rheology::newtonian(1e-4 * c.density_kg_m3);
  const double gap = c.outerRadius_m - c.innerRadius_m, nu = 1e-4;
  c.omega_rad_s = std::sqrt(1e4 * nu * nu / (c.innerRadius_m * gap * gap * gap));  // Ta = 1e4
  c.axialLength_m = 2.0 * gap;
  c.endTime_s = 0.25;
  c.averageFrom_s = 0.15;
  const SegmentCheckResult r = runSegmentCheck(c);
  EXPECT_NEAR(r.taylorNumber, 1e4, 1.0);
  EXPECT_NEAR(r.strip.torque_Nm_m / r.expectedTorque_Nm_m, 1.0, 0.05);
  EXPECT_NEAR(r.torqueDifference, 0.0, 0.06);
  EXPECT_LT(r.segment.axialFluctuation, 0.01);
}
