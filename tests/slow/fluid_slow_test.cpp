// Fine-resolution MPS cases (label slow, not in CI): convergence of Poiseuille and Couette at
// three spacings with the observed order, the eccentric journal bearing and the 2-D dam break.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "annulus/fluid/cases.hpp"

using namespace annulus::fluid;

namespace {
double observedOrder(double coarseError, double fineError, double ratio) {
  return std::log(coarseError / fineError) / std::log(ratio);
}
}  // namespace

TEST(FluidSlow, PlanePoiseuilleConvergesAtThreeSpacings) {
  const double spacings[] = {0.001, 0.0005, 0.00025};
  double errors[3];
  for (int k = 0; k < 3; ++k) {
    PoiseuilleCase c;
    c.spacing_m = spacings[k];
    c.endTime_s = 0.12;
    errors[k] = runPlanePoiseuille(c).l2Error;
    std::printf("poiseuille l = %.5f m: L2 %.5f\n", spacings[k], errors[k]);
  }
  std::printf("poiseuille observed order %.2f (coarse pair), %.2f (fine pair)\n", observedOrder(errors[0], errors[1], 2.0),
              observedOrder(errors[1], errors[2], 2.0));
  constexpr double kTolerance = 0.03;
  EXPECT_LT(errors[2], kTolerance);
  EXPECT_LT(errors[2], errors[0]);
}

TEST(FluidSlow, TaylorCouetteConvergesAtThreeSpacings) {
  const double spacings[] = {0.000625, 0.0003125, 0.00015625};  // 4, 8, 16 particles across
  double errors[3];
  for (int k = 0; k < 3; ++k) {
    CouetteCase c;
    c.spacing_m = spacings[k];
    c.endTime_s = 0.0045;
    c.averageFrom_s = 0.0035;
    errors[k] = runCouette(c).torqueRelativeError;
    std::printf("couette l = %.6f m: torque error %.5f\n", spacings[k], errors[k]);
  }
  std::printf("couette observed order %.2f (coarse pair), %.2f (fine pair)\n", observedOrder(errors[0], errors[1], 2.0),
              observedOrder(errors[1], errors[2], 2.0));
  constexpr double kTolerance = 0.05;
  EXPECT_LT(errors[2], kTolerance);
}

TEST(FluidSlow, EccentricJournalBearingForceWithin15PercentAttitudeWithin10Degrees) {
  CouetteCase c;  // eccentricity ratio 0.5, 8 particles across the concentric gap, Re 0.49
  c.spacing_m = 0.0003125;
  c.eccentricityRatio = 0.5;
  c.endTime_s = 0.005;
  c.averageFrom_s = 0.004;
  const CouetteResult r = runCouette(c);
  std::printf("journal bearing: |F|/L %.2f vs %.2f N/m (error %.4f), attitude %.2f deg vs 90, Re %.3f\n", r.forcePerLength_N_m,
              r.expectedForcePerLength_N_m, r.forceRelativeError, r.attitudeAngle_deg, r.reynolds);
  constexpr double kForceTolerance = 0.15;
  constexpr double kAttitudeTolerance_deg = 10.0;
  EXPECT_LT(r.forceRelativeError, kForceTolerance);
  EXPECT_LT(std::abs(r.attitudeAngle_deg - 90.0), kAttitudeTolerance_deg);
}

TEST(FluidSlow, DamBreakSurgeFrontAgainstMartinMoyceWithin10Percent) {
  DamBreakCase c;  // a = 0.1 m, 20 particles across the column
  c.endT = 3.0;
  const DamBreakResult r = runDamBreak(c);
  for (const SurgePoint& p : r.points) std::printf("dam break T %.3f: Z %.3f computed, %.3f measured\n", p.T, p.computedZ, p.measuredZ);
  std::printf("dam break: max relative error %.4f, mean offset %+.3f a (positive: the computed front leads)\n",
              r.maxRelativeError, r.meanOffset);
  constexpr double kTolerance = 0.10;
  EXPECT_LT(r.maxRelativeError, kTolerance);
}
