// Fine-resolution MPS cases (label slow, not in CI): convergence of Poiseuille and Couette at
// three spacings with the observed order, the eccentric journal bearing, the 2-D dam break and
// the concentric spinning pipe at the study's 600 rpm.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "annulus/fluid/cases.hpp"
#include "annulus/fluid/mps_solver.hpp"
#include "annulus/fluid/particles.hpp"
#include "annulus/fluid/rheology.hpp"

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

// The study's annulus (R2 = 35.5 mm, R1 = 38 mm, water) with the pipe spinning at 600 rpm and held
// concentric: by symmetry the net lateral force on the pipe is zero and the torque is Couette's
// 4 pi mu omega R1^2 R2^2 / (R1^2 - R2^2) per metre (laminar; Ta 2.2e6 is above the Taylor limit,
// so a 2-D strip can only be compared with the laminar value). Tolerances: |F| below 5 % of the
// string's buoyed weight per metre (70 N/m -> 3.5 N/m), torque within 30 %. KNOWN FAILURE
// (measured 2026-12-12): max |F| after 15 ms 1300 N/m at l = 0.6 mm and 17709 N/m at 0.3 mm,
// growing in time; torque 0.0407 and 0.0709 N m/m against Couette's 0.00782 (5.2x and 9.1x). This pressure noise on a spinning wall is what
// makes the two-way coupled runs at operating rpm blow up (issue notes of Fluid and Coupled solver).
TEST(FluidSlow, ConcentricSpinningPipeFeelsNoNetLateralForceAndCouetteTorque) {
  for (double spacing : {6e-4, 3e-4}) {
    AnnulusSpec spec;
    spec.innerRadius_m = 0.0355;
    spec.outerRadius_m = 0.038;
    spec.spacing_m = spacing;
    FluidProperties fp;
    fp.density_kg_m3 = 1000;
    annulus::RheologySpec rs;
    rs.model = annulus::RheologyModel::Newtonian;
    rs.kinematicViscosity_m2_s = 1e-6;
    fp.rheology = Rheology::fromSpec(rs, 1000);
    MpsOptions mo;
    mo.axialField = true;
    MpsSolver s(makeAnnulus2d(spec), fp, mo);
    const int wall = s.wallIndex("inner");
    const double omega = 62.83;
    double t = 0, maxForce = 0, torque = 0;
    while (t < 0.03) {
      s.setWallMotion(wall, Vec3::Zero(), Vec3::Zero(), omega * std::min(1.0, t / 0.01));
      const double dt = s.stableTimeStep_s();
      s.step(dt);
      t += dt;
      if (t > 0.015) {
        maxForce = std::max(maxForce, s.wallLoad(wall).force_N().norm());
        torque = s.wallLoad(wall).torque_Nm.z();
      }
    }
    const double R1 = 0.038, R2 = 0.0355;
    const double couette = 4 * 3.141592653589793 * 1e-3 * omega * R1 * R1 * R2 * R2 / (R1 * R1 - R2 * R2);
    EXPECT_LT(maxForce, 3.5) << "spacing " << spacing << ": net lateral force N/m";
    EXPECT_NEAR(std::abs(torque), couette, 0.3 * couette) << "spacing " << spacing << ": torque N m/m";
  }
}
