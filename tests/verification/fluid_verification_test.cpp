// MPS fluid verification cases at CI resolution (coarse); the fine runs, the convergence study,
// the eccentric journal bearing and the dam break are in tests/slow/fluid_slow_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "annulus/fluid/cases.hpp"

using namespace annulus::fluid;

namespace {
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
  std::printf("hydrostatic: p_bottom %.2f Pa vs rho g H %.2f Pa: error %.4f (P=0 particles at %.4f m; %d particles, %d steps)\n",
              r.bottomPressure_Pa, r.nominalPressure_Pa, r.relativeError, r.effectiveDepth_m, r.fluidParticles, r.steps);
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
  std::printf("poiseuille: L2 %.4f, umax %.5f vs %.5f, %d steps\n", r.l2Error, r.maxVelocity_m_s, r.expectedMaxVelocity_m_s, r.steps);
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
  std::printf("power-law poiseuille: L2 %.4f, umax %.5f vs %.5f, %d steps\n", r.l2Error, r.maxVelocity_m_s,
              r.expectedMaxVelocity_m_s, r.steps);
  constexpr double kTolerance = 0.05;
  EXPECT_LT(r.l2Error, kTolerance);
}

TEST(FluidVerification, TaylorCouetteStudyAnnulusTorqueWithin5Percent) {
  CouetteCase c;  // R 35.5 / 38 mm, 5 particles across the gap, omega 10 rad/s, mu 1.8 Pa s: Re 0.49
  c.endTime_s = 0.0045;
  c.averageFrom_s = 0.0035;
  const CouetteResult r = runCouette(c);
  std::printf("couette: T/L %.5f vs %.5f N m/m, error %.4f, Re %.3f, %d steps, %d fluid particles\n", r.torquePerLength_Nm_m,
              r.expectedTorquePerLength_Nm_m, r.torqueRelativeError, r.reynolds, r.steps, r.fluidParticles);
  constexpr double kTolerance = 0.05;
  EXPECT_LT(r.torqueRelativeError, kTolerance);
}
