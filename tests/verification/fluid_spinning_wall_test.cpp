// MPS strip cases at the study's operating point (docs/physics.md sec. 7 and 9), CI resolution
// (0.6 mm spacing, 4 particles across the 2.5 mm concentric gap):
// - a pipe oscillating sideways in the confined annulus carries the potential-flow added mass
//   C_m rho pi R2^2 (C_m = (R1^2 + R2^2) / (R1^2 - R2^2) = 14.7, 58.3 kg/m of water);
// - a concentric pipe spun at 600 rpm in water (Re 5,600, the spin-up Stokes layer thinner than one
// spacing) feels
//   no spurious lateral force either: the pressure noise of a fast tangential wall once pushed
//   it with 1e2-1e4 N/m (against 70 N/m of string weight) and blew up every two-way run.
// The same spin in the study's most viscous fluid (Couette torque) is in tests/slow (2 min).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "annulus/fluid/mps_solver.hpp"
#include "annulus/fluid/particles.hpp"
#include "annulus/fluid/rheology.hpp"
#include "support/study_strip.hpp"

using namespace annulus::fluid;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kHoleRadius_m = 0.038, kPipeRadius_m = 0.0355;

struct SpinResult {
  double maxForce_N_m = 0.0;   // largest instantaneous |F| on the pipe after the ramp
  double meanForce_N_m = 0.0;  // |time-mean F| after the ramp
  double meanTorque_Nm_m = 0.0;
  double meanSpeedNextToPipe_m_s = 0.0;
};

// Spin the concentric pipe up to omega over rampTime, hold until endTime; statistics after the
// ramp.
SpinResult spin(MpsSolver& s, double omega_rad_s, double rampTime_s, double averageFrom_s,
                double endTime_s) {
  const int wall = s.wallIndex("inner");
  SpinResult r;
  Vec3 forceSum = Vec3::Zero();
  double torqueSum = 0.0, span = 0.0, t = 0.0;
  while (t < endTime_s) {
    s.setWallMotion(wall, Vec3::Zero(), Vec3::Zero(), omega_rad_s * std::min(1.0, t / rampTime_s));
    const double dt = s.stableTimeStep_s();
    s.step(dt);
    t += dt;
    if (t < averageFrom_s) continue;
    const WallLoad& load = s.wallLoad(wall);
    r.maxForce_N_m = std::max(r.maxForce_N_m, load.force_N().norm());
    forceSum += dt * load.force_N();
    torqueSum += dt * load.torque_Nm.z();
    span += dt;
  }
  r.meanForce_N_m = forceSum.norm() / span;
  r.meanTorque_Nm_m = torqueSum / span;
  const ParticleSet& ps = s.particles();
  const double l = s.domain().spacing_m;
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Vec3& x = ps.position_m[i];
    const double radius = std::hypot(x.x(), x.y());
    if (ps.kind[i] != ParticleKind::Fluid || radius > kPipeRadius_m + 1.5 * l) continue;
    sum += (x.x() * ps.velocity_m_s[i].y() - x.y() * ps.velocity_m_s[i].x()) / radius;
    ++count;
  }
  r.meanSpeedNextToPipe_m_s = count ? sum / count : 0.0;
  return r;
}

}  // namespace

TEST(FluidVerification, ConfinedAnnulusAddedMassOfOscillatingPipeWithin10PercentOfPotentialFlow) {
  // x = A sin(w t) at 30 Hz (the wet ring-down's frequency), A = 0.1 mm; water. The in-phase
  // force over the 2nd and 3rd periods gives m_a = -<F, -sin> / (A w^2 / 2). The Stokes layer
  // (0.10 mm) is 4% of the gap, so the viscous correction is a few per cent: tolerance 10%.
  // Measured: 62.94 kg/m (+8.0%); 61.09 (+4.8%) before the density term took the stable step.
  MpsSolver s = annulus::test::studyAnnulusStrip(6e-4, 1e-6);
  const int wall = s.wallIndex("inner");
  const double f = 30.0, w = 2.0 * kPi * f, amplitude = 1e-4, period = 1.0 / f;
  double t = 0.0, inPhase = 0.0, span = 0.0;
  while (t < 3.0 * period) {
    s.setWallMotion(wall, Vec3(amplitude * std::sin(w * t), 0, 0),
                    Vec3(amplitude * w * std::cos(w * t), 0, 0), 0.0);
    const double dt = std::min(s.stableTimeStep_s(), period / 200.0);
    s.step(dt);
    t += dt;
    if (t < period) continue;
    inPhase += s.wallLoad(wall).force_N().x() * std::sin(w * (t - 0.5 * dt)) * dt;
    span += dt;
  }
  const double addedMass = 2.0 * inPhase / span / (amplitude * w * w);
  const double cm = (kHoleRadius_m * kHoleRadius_m + kPipeRadius_m * kPipeRadius_m) /
                    (kHoleRadius_m * kHoleRadius_m - kPipeRadius_m * kPipeRadius_m);
  const double potential = cm * 1000.0 * kPi * kPipeRadius_m * kPipeRadius_m;
  std::printf("confined added mass: %.2f kg/m vs potential flow %.2f (C_m %.2f): %+.1f%%\n",
              addedMass, potential, cm, 100.0 * (addedMass / potential - 1.0));
  EXPECT_NEAR(addedMass, potential, 0.10 * potential);
}

TEST(FluidVerification, SpinningPipeAt600RpmInWaterFeelsNoSpuriousLateralForce) {
  // Re 5,600: a 2-D laminar strip is outside its validity (docs/physics.md sec. 9) and in 30 ms the
  // Stokes layer sqrt(nu t) = 0.17 mm is thinner than a spacing; what must hold is symmetry.
  // Measured before the fix (same case): max |F| 490 N/m at 0.6 mm, 17,709 N/m at 0.3 mm.
  MpsSolver s = annulus::test::studyAnnulusStrip(6e-4, 1e-6);
  const double omega = 600.0 * 2.0 * kPi / 60.0;
  const SpinResult r = spin(s, omega, 0.01, 0.01, 0.03);
  std::printf(
      "600 rpm, water: lateral force mean %.3f, max %.3f N/m; torque %.4f N m/m; fluid next to the "
      "pipe %.3f m/s\n",
      r.meanForce_N_m, r.maxForce_N_m, r.meanTorque_Nm_m, r.meanSpeedNextToPipe_m_s);
  // Against the string's buoyed weight of ~70 N/m: the time-mean (what the coupling exchanges,
  // averaged over a structure step) within 5% of it, no single step above it.
  EXPECT_LT(r.meanForce_N_m, 3.5);
  EXPECT_LT(r.maxForce_N_m, 70.0);
  // The wall drags the fluid (no-slip carries the spin into the viscous term): the first layer
  // moves, far below the wall's 2.2 m/s this early.
  EXPECT_GT(r.meanSpeedNextToPipe_m_s, 0.05);
  EXPECT_LT(r.meanSpeedNextToPipe_m_s, 1.0);
}
