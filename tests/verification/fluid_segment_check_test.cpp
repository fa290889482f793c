// What a 2.5-D strip misses (annulus/fluid/segment_check.hpp): a strip and a 3-D periodic segment
// of the same annulus, run side by side from the same start.
// - Taylor-Couette far below the vortex onset (Ta 0.002 against ~1,700): the flow is z-invariant,
//   so the segment must give the strip's torque (within 3 %), no lateral force on the concentric
//   pipe (below 5 % of |T| / R2 on both) and let its seeded axial velocity decay (below 1e-3 of
//   the wall speed from 1e-3 at the start). 4 ms of the default small annulus (R2 5 mm, R1 7.5 mm,
//   0.5 mm spacing, 8 slices): about 10 s on one core.
// Above the onset the segment's axial fluctuations and excess torque are what the strips leave out;
// that run is too long for CI (README, "Known limits").
#include <gtest/gtest.h>

#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/fluid/segment_check.hpp"

using namespace annulus::fluid;

TEST(SegmentCheck, TaylorCouetteBelowOnsetStripEqualsPeriodicSegment) {
  SegmentCheckCase c;  // small viscous annulus: nu 1e-3 m2/s, 5 rad/s
  c.endTime_s = 0.004;
  c.averageFrom_s = 0.003;
  const SegmentCheckResult r = runSegmentCheck(c);
  EXPECT_LT(r.taylorNumber, 1.0);
  EXPECT_LT(r.segment.torque_Nm_m, 0.0);  // the fluid resists the spin
  EXPECT_NEAR(r.torqueDifference, 0.0, 0.03)
      << "strip " << r.strip.torque_Nm_m << " segment " << r.segment.torque_Nm_m;
  const double scale = std::abs(r.strip.torque_Nm_m) / c.innerRadius_m;
  EXPECT_LT(r.strip.force_N_m, 0.05 * scale);
  EXPECT_LT(r.segment.force_N_m, 0.05 * scale);
  EXPECT_LT(r.segment.axialFluctuation, 1e-3);
  EXPECT_EQ(r.strip.axialFluctuation,
            0.0);  // no axial flow, and the strip's axial field stays zero
  EXPECT_GT(r.segment.fluidParticles,
            7 * r.strip.fluidParticles);  // 8 slices of the strip's section
}

TEST(SegmentCheck, RejectsASegmentShorterThanTwoSearchRadii) {
  SegmentCheckCase c;
  c.axialLength_m = 5.0 * c.spacing_m;
  try {
    runSegmentCheck(c);
    FAIL() << "expected an InputError";
  } catch (const annulus::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("segment.axial_length_m"), std::string::npos) << e.what();
  }
}
