// Fine-resolution MPS cases (label slow, not in CI): convergence of Poiseuille and Couette at
// three spacings with the observed order, the eccentric journal bearing, the 2-D dam break and
// the concentric spinning pipe at the study's 600 rpm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "annulus/fluid/cases.hpp"
#include "annulus/fluid/mps_solver.hpp"
#include "annulus/fluid/particles.hpp"
#include "annulus/fluid/rheology.hpp"
#include "support/study_strip.hpp"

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
  std::printf("poiseuille observed order %.2f (coarse pair), %.2f (fine pair)\n",
              observedOrder(errors[0], errors[1], 2.0), observedOrder(errors[1], errors[2], 2.0));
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
  std::printf("couette observed order %.2f (coarse pair), %.2f (fine pair)\n",
              observedOrder(errors[0], errors[1], 2.0), observedOrder(errors[1], errors[2], 2.0));
  constexpr double kTolerance = 0.05;
  EXPECT_LT(errors[2], kTolerance);
}

// The dam break at twice the CI resolution (40 particles across the column): the front, and the
// fitted delay of the experiment's clock, must not depend on the spacing.
TEST(FluidSlow, DamBreakSurgeFrontAt40ParticlesAcrossWithin10PercentAfterTheReleaseDelay) {
  DamBreakCase coarse, fine;
  fine.spacing_m = 0.5 * coarse.spacing_m;
  const DamBreakResult rc = runDamBreak(coarse), rf = runDamBreak(fine);
  std::printf(
      "dam break 20 / 40 across: raw max error %.4f / %.4f, delay dT %.3f / %.3f, error after it "
      "%.4f / %.4f\n",
      rc.maxRelativeError, rf.maxRelativeError, rc.timeShiftT, rf.timeShiftT,
      rc.maxRelativeErrorShifted, rf.maxRelativeErrorShifted);
  constexpr double kTolerance = 0.10;
  constexpr double kDelayChangeT = 0.05;
  EXPECT_LT(rf.maxRelativeErrorShifted, kTolerance);
  EXPECT_LT(std::abs(rf.timeShiftT - rc.timeShiftT), kDelayChangeT);
}

namespace {
// Spin up to 600 rpm over 10 ms; time-mean force vector and torque over [from, to].
void spinAt600Rpm(MpsSolver& s, double from_s, double to_s, double& meanForce, double& maxForce,
                  double& meanTorque) {
  const int wall = s.wallIndex("inner");
  const double omega = 62.83;
  double t = 0, span = 0, torque = 0;
  Vec3 force = Vec3::Zero();
  maxForce = 0;
  while (t < to_s) {
    s.setWallMotion(wall, Vec3::Zero(), Vec3::Zero(), omega * std::min(1.0, t / 0.01));
    const double dt = s.stableTimeStep_s();
    s.step(dt);
    t += dt;
    if (t < from_s) continue;
    force += dt * s.wallLoad(wall).force_N();
    torque += dt * s.wallLoad(wall).torque_Nm.z();
    maxForce = std::max(maxForce, s.wallLoad(wall).force_N().norm());
    span += dt;
  }
  meanForce = force.norm() / span;
  meanTorque = torque / span;
}
}  // namespace

// Concentric pipe at the study's 600 rpm in water, at 0.6 and 0.3 mm: the time-mean lateral
// force must stay within 5% of the buoyed string weight (70 N/m). (No torque check against steady
// Couette: in 30 ms water has not spun up; its diffusion time across the gap is c^2/nu = 6 s.)
// KNOWN FAILURE at 0.3 mm (0.6 mm: mean 1.21, max 66.0 N/m; 0.3 mm: mean 5.94, max 1400 N/m;
// docs/known-limits.md). What is left is a whole-ring sloshing mode (a uniform pressure gradient
// across the annulus, the PPE correction injecting net fluid momentum each step);
// MpsOptions::kinematicMomentum removes most of it but is off by default because it breaks the
// coupled ring-down (docs/performance-history.md sec. 3).
TEST(FluidSlow, ConcentricSpinningPipeInWaterFeelsNoNetLateralForce) {
  for (double spacing : {6e-4, 3e-4}) {
    MpsSolver s = annulus::test::studyAnnulusStrip(spacing, 1e-6);
    double mean = 0, peak = 0, torque = 0;
    spinAt600Rpm(s, 0.01, 0.03, mean, peak, torque);
    std::printf(
        "600 rpm water, spacing %.1e m: lateral force mean %.3f max %.3f N/m, torque %.4f N m/m\n",
        spacing, mean, peak, torque);
    EXPECT_LT(mean, 3.5) << "spacing " << spacing;
  }
}

// The same spin in the study's most viscous fluid, nu = 9e-5 m2/s (Re 62, laminar): steady
// Taylor-Couette torque after 0.2 s (diffusion time 0.07 s). Tolerance 10% at 4 particles
// across the gap (the low-Re CI case holds 5%); time-mean lateral force below 1 N/m.
TEST(FluidSlow, SpinningPipeAt600RpmInViscousMudCouetteTorqueWithin10Percent) {
  MpsSolver s = annulus::test::studyAnnulusStrip(6e-4, 9e-5);
  double mean = 0, peak = 0, torque = 0;
  spinAt600Rpm(s, 0.20, 0.25, mean, peak, torque);
  const double R1 = 0.038, R2 = 0.0355;
  const double couette =
      4 * 3.141592653589793 * 0.09 * 62.83 * R1 * R1 * R2 * R2 / (R1 * R1 - R2 * R2);
  std::printf(
      "600 rpm nu 9e-5: torque %.5f vs Couette %.5f N m/m (%+.1f%%); lateral force mean %.3f max "
      "%.3f N/m\n",
      std::abs(torque), couette, 100 * (std::abs(torque) / couette - 1), mean, peak);
  EXPECT_NEAR(std::abs(torque), couette, 0.10 * couette);
  EXPECT_LT(mean, 1.0);
}
