// MPS fluid verification cases at CI resolution (coarse); the fine runs and the convergence
// studies are in tests/slow/fluid_slow_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "annulus/fluid/annular_strip.hpp"
#include "annulus/fluid/cases.hpp"

using namespace annulus::fluid;

namespace {
constexpr double kPiForTest = 3.14159265358979323846;

// One settled tank serves both hydrostatic checks (mean and frame-to-frame noise).
const HydrostaticResult& settledTank() {
  static const HydrostaticResult r = [] {
    HydrostaticCase c;  // 0.2 m of water, 20 particles deep, 1.5 s (statistics after 1 s)
    return runHydrostaticTank(c);
  }();
  return r;
}
}  // namespace

TEST(FluidVerification, HydrostaticTankBottomPressureMatchesRhoGHWithin2Percent) {
  const HydrostaticResult& r = settledTank();
  std::printf(
      "hydrostatic: p_bottom %.2f Pa vs rho g H %.2f Pa: error %.4f (P=0 particles at %.4f m; %d "
      "particles, %d steps)\n",
      r.bottomPressure_Pa, r.nominalPressure_Pa, r.relativeError, r.effectiveDepth_m,
      r.fluidParticles, r.steps);
  constexpr double kTolerance = 0.02;
  EXPECT_LT(r.relativeError, kTolerance);
}

TEST(FluidVerification, HydrostaticPressureNoiseBelow2PercentOfRhoGH) {
  const HydrostaticResult& r = settledTank();
  std::printf("hydrostatic noise: std %.2f Pa = %.4f of rho g H\n", r.noiseStd_Pa, r.noiseRelative);
  constexpr double kTolerance = 0.02;  // frame-to-frame std of the bottom pressure / (rho g H)
  EXPECT_LT(r.noiseRelative, kTolerance);
}

TEST(FluidVerification, PlanePoiseuilleSteadyProfileL2Within3Percent) {
  PoiseuilleCase c;  // h = 10 mm, 20 particles across, mu = 1 Pa s, G = 800 Pa/m: Re = 0.1
  c.endTime_s = 0.15;
  const ProfileResult r = runPlanePoiseuille(c);
  std::printf("poiseuille: L2 %.4f, umax %.5f vs %.5f, %d steps\n", r.l2Error, r.maxVelocity_m_s,
              r.expectedMaxVelocity_m_s, r.steps);
  constexpr double kTolerance = 0.03;
  EXPECT_LT(r.l2Error, kTolerance);
}

TEST(FluidVerification, PowerLawPlanePoiseuilleProfileWithin5Percent) {
  PoiseuilleCase c;
  // n = 0.7, K = 0.8 Pa s^0.7, G = 484 Pa/m: u_max ~ 1 cm/s, wall shear rate ~ 4.9 1/s, wall
  // viscosity ~ 0.5 Pa s; the viscosity cap (5 Pa s) only acts where the shear rate is below
  // 1/2000 of the wall's, the central 0.5% of the channel.
  c.rheology = Rheology::powerLaw(0.8, 0.7, 5.0);
  c.pressureGradient_Pa_m = 484.0;
  c.spacing_m = 0.000625;
  c.endTime_s = 0.15;
  const ProfileResult r = runPlanePoiseuille(c);
  std::printf("power-law poiseuille: L2 %.4f, umax %.5f vs %.5f, %d steps\n", r.l2Error,
              r.maxVelocity_m_s, r.expectedMaxVelocity_m_s, r.steps);
  constexpr double kTolerance = 0.05;
  EXPECT_LT(r.l2Error, kTolerance);
}

TEST(FluidVerification, TaylorCouetteStudyAnnulusTorqueWithin5Percent) {
  CouetteCase
      c;  // R 35.5 / 38 mm, 5 particles across the gap, omega 10 rad/s, mu 1.8 Pa s: Re 0.49
  c.endTime_s = 0.0045;
  c.averageFrom_s = 0.0035;
  const CouetteResult r = runCouette(c);
  std::printf(
      "couette: T/L %.5f vs %.5f N m/m, error %.4f, Re %.3f, %d steps, %d fluid particles\n",
      r.torquePerLength_Nm_m, r.expectedTorquePerLength_Nm_m, r.torqueRelativeError, r.reynolds,
      r.steps, r.fluidParticles);
  constexpr double kTolerance = 0.05;
  EXPECT_LT(r.torqueRelativeError, kTolerance);
}

TEST(FluidVerification, EccentricJournalBearingForceWithin15PercentAttitudeWithin10Degrees) {
  CouetteCase c;  // eccentricity ratio 0.5, 8 particles across the concentric gap, Re 0.49
  c.spacing_m = 0.0003125;
  c.eccentricityRatio = 0.5;
  c.endTime_s = 0.005;
  c.averageFrom_s = 0.004;
  const CouetteResult r = runCouette(c);
  std::printf(
      "journal bearing: |F|/L %.2f vs %.2f N/m (error %.4f), attitude %.2f deg vs 90, Re %.3f\n",
      r.forcePerLength_N_m, r.expectedForcePerLength_N_m, r.forceRelativeError, r.attitudeAngle_deg,
      r.reynolds);
  constexpr double kForceTolerance = 0.15;
  constexpr double kAttitudeTolerance_deg = 10.0;
  EXPECT_LT(r.forceRelativeError, kForceTolerance);
  EXPECT_LT(std::abs(r.attitudeAngle_deg - 90.0), kAttitudeTolerance_deg);
}

// Martin & Moyce's column is released by removing a diaphragm; the measured fronts start late on
// the experiment's clock (both columns, a = 1.125 and 2.25 in), and computed fronts lead it. The
// comparison fits one delay dT of the measured clock, bounded by 0.4 (22 ms at a = 2.25 in), and
// asserts the front within 10% at every sample after that shift: the front's speed and shape must
// match; only the time origin is free. The unshifted error is printed (20% at the first samples).
TEST(FluidVerification, DamBreakSurgeFrontAgainstMartinMoyceWithin10Percent) {
  DamBreakCase c;  // a = 0.1 m, 20 particles across the column
  c.endT = 3.0;
  const DamBreakResult r = runDamBreak(c);
  for (const SurgePoint& p : r.points)
    std::printf("dam break T %.3f: Z %.3f computed, %.3f measured\n", p.T, p.computedZ,
                p.measuredZ);
  std::printf(
      "dam break: on the experiment's clock max relative error %.4f, mean offset %+.3f a "
      "(positive: the computed front leads)\n",
      r.maxRelativeError, r.meanOffset);
  std::printf(
      "dam break: fitted delay of the measured clock dT %.3f (%.1f ms at a = 2.25 in), max "
      "relative error after it %.4f\n",
      r.timeShiftT, 1e3 * r.timeShiftT / std::sqrt(2.0 * 9.80665 / 0.05715),
      r.maxRelativeErrorShifted);
  constexpr double kTolerance = 0.10;
  constexpr double kLargestDelayT = 0.4;
  ASSERT_GE(r.points.size(), 9u);
  EXPECT_LT(r.maxRelativeErrorShifted, kTolerance);
  EXPECT_LE(r.timeShiftT, kLargestDelayT);
  // The computed front leads (a delay, not an advance, of the experiment).
  EXPECT_GT(r.meanOffset, 0.0);
}

// Concentric annular Poiseuille flow (Bird, Stewart & Lightfoot, sec. 2.4): the axial viscous drag
// on the inner cylinder per unit length, for flow rate Q between radii a < b, is
//   F = 4 mu Q [(b^2 - a^2)/ln(b/a) - 2 a^2] / [b^4 - a^4 - (b^2 - a^2)^2/ln(b/a)],
// the drag the coupled solver hands the string's axial DOF. The slim-hole annulus (71 mm pipe in
// a 76 mm hole) at 8 particles across the gap, laminar (Re 72), after 6 viscous e-folding times.
TEST(FluidVerification, ConcentricAnnularPoiseuilleInnerWallDragWithin10Percent) {
  AnnularStripConfig c;
  c.innerRadius_m = 0.0355;
  c.outerRadius_m = 0.038;
  c.spacing_m = 0.0025 / 8;
  c.density_kg_m3 = 1000.0;
  const double mu = 0.1;
  c.rheology = Rheology::newtonian(mu);
  c.flowRate_m3_s = 50.0 / 60000.0;
  c.options = AnnularStripConfig::defaultOptions();
  AnnularStrip strip(c);
  const double a = c.innerRadius_m, b = c.outerRadius_m, gap = b - a;
  const double eFold_s = gap * gap / (kPiForTest * kPiForTest * mu / c.density_kg_m3);
  strip.advance(6.0 * eFold_s);
  strip.advance(eFold_s);  // the mean over one more e-fold
  const double lnr = std::log(b / a), d2 = b * b - a * a;
  const double expected = 4.0 * mu * c.flowRate_m3_s * (d2 / lnr - 2.0 * a * a) /
                          (b * b * b * b - a * a * a * a - d2 * d2 / lnr);
  const double drag = strip.innerWallLoads().axialDrag_N_m;
  const double error = std::abs(drag - expected) / expected;
  std::printf(
      "annular poiseuille: inner drag %.4f N/m vs %.4f N/m: error %.4f (%.1f ms simulated)\n", drag,
      expected, error, 7e3 * eFold_s);
  constexpr double kTolerance = 0.10;  // 8 particles across the gap
  EXPECT_GT(drag, 0.0) << "the flow drags the pipe along with it";
  EXPECT_LT(error, kTolerance);
}
