// MPS fluid verification cases (coarse for CI; finer runs in tests/slow/fluid_convergence_test.cpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "annulus/fluid/cases.hpp"

using namespace annulus::fluid;

TEST(FluidVerification, HydrostaticTankBottomPressureWithin2Percent) {
  HydrostaticCase c;
  const HydrostaticResult r = runHydrostaticTank(c);
  std::printf("hydrostatic: p_bottom %.2f Pa, rho g H_eff %.2f Pa (H_eff %.4f m), rho g H %.2f, err %.4f, noise %.4f, steps %d\n",
              r.bottomPressure_Pa, r.expectedPressure_Pa, r.effectiveDepth_m, r.nominalPressure_Pa, r.relativeError,
              r.noiseRelative, r.steps);
  constexpr double kTolerance = 0.02;
  EXPECT_LT(r.relativeError, kTolerance);
  constexpr double kNoiseTolerance = 0.02;  // std of bottom pressure / (rho g H)
  EXPECT_LT(r.noiseRelative, kNoiseTolerance);
}

TEST(FluidVerification, PlanePoiseuilleNewtonianL2Within3Percent) {
  PoiseuilleCase c;
  const ProfileResult r = runPlanePoiseuille(c);
  std::printf("poiseuille: L2 %.4f, umax %.5f vs %.5f, steps %d\n", r.l2Error, r.maxVelocity_m_s,
              r.expectedMaxVelocity_m_s, r.steps);
  constexpr double kTolerance = 0.03;
  EXPECT_LT(r.l2Error, kTolerance);
}

TEST(FluidVerification, TaylorCouetteStudyAnnulusTorqueWithin5Percent) {
  CouetteCase c;
  const CouetteResult r = runCouette(c);
  std::printf("couette: T/L %.5f vs %.5f, err %.4f, Re %.3f, steps %d, fluid %d\n", r.torquePerLength_Nm_m,
              r.expectedTorquePerLength_Nm_m, r.torqueRelativeError, r.reynolds, r.steps, r.fluidParticles);
  constexpr double kTolerance = 0.05;
  EXPECT_LT(r.torqueRelativeError, kTolerance);
}

TEST(FluidVerification, PowerLawPlanePoiseuilleProfileWithin5Percent) {
  PoiseuilleCase c;
  // n = 0.5, K = 0.1 Pa s^0.5, G = 49 Pa/m: u_max ~ 1 cm/s, wall shear rate ~ 6 1/s.
  c.rheology = Rheology::powerLaw(0.1, 0.5, 0.5);
  c.pressureGradient_Pa_m = 49.0;
  c.endTime_s = 0.6;
  const ProfileResult r = runPlanePoiseuille(c);
  std::printf("power-law poiseuille: L2 %.4f, umax %.5f vs %.5f, steps %d\n", r.l2Error, r.maxVelocity_m_s,
              r.expectedMaxVelocity_m_s, r.steps);
  constexpr double kTolerance = 0.05;
  EXPECT_LT(r.l2Error, kTolerance);
}
