// Soft-string torque & drag against closed forms (docs/torque-drag.md sec. 5). Each case states
// its tolerance; the RK4 sweep with 1 m cells is exact to round-off on straight cells and within
// 1e-9 on curved ones for these curvatures.
#include <gtest/gtest.h>

#include <cmath>

#include "support/well_cases.hpp"

using namespace annulus;
using namespace annulus::test;
using well::OperationKind;

namespace {

double weightOf(const well::Well& w) {
  return well::buoyedWeight_N_m(w.stringComponents[0], w.mudDensity_kg_m3);
}

// Vertical string: hookload = buoyed weight x length for every operation; no torque.
TEST(WellVerticalString, HookloadIsBuoyedWeightTimesLengthNoTorque) {
  const well::Well w = simpleWell({{0, 0, 0}, {3000, 0, 0}}, 0.3);
  const double wL = weightOf(w) * 3000.0;
  for (OperationKind k :
       {OperationKind::PickUp, OperationKind::SlackOff, OperationKind::RotatingOffBottom}) {
    const auto r = solveOp(w, op(k));
    EXPECT_NEAR(r.hookload_N, wL, 1e-9 * wL) << well::toString(k);
    EXPECT_NEAR(r.surfaceTorque_Nm, 0.0, 1e-9) << well::toString(k);
    for (const auto& s : r.stations) EXPECT_NEAR(s.sideForce_N_m, 0.0, 1e-9);
  }
  // Buoyancy: (1 - 1200 / 7850) of the steel weight in air.
  const double air_N_m = 0.25 * kPi * (0.127 * 0.127 - 0.1086 * 0.1086) * 7850 * 9.80665;
  EXPECT_NEAR(weightOf(w), air_N_m * (1.0 - 1200.0 / 7850.0), 1e-12 * air_N_m);
}

// Straight inclined string: w L (cos a +- mu sin a), rotating torque mu w L r sin a.
TEST(WellStraightInclinedString, PickUpSlackOffAndTorqueMatchClosedForm) {
  const double a = deg(60), mu = 0.25, L = 2000.0, r = 0.5 * 0.127;
  const well::Well w = simpleWell({{0, 60, 45}, {L, 60, 45}}, mu);
  const double wl = weightOf(w) * L;
  const double tol = 1e-9 * wl;
  EXPECT_NEAR(solveOp(w, op(OperationKind::PickUp)).hookload_N,
              wl * (std::cos(a) + mu * std::sin(a)), tol);
  EXPECT_NEAR(solveOp(w, op(OperationKind::SlackOff)).hookload_N,
              wl * (std::cos(a) - mu * std::sin(a)), tol);
  const auto rot = solveOp(w, op(OperationKind::RotatingOffBottom));
  EXPECT_NEAR(rot.hookload_N, wl * std::cos(a), tol);
  EXPECT_NEAR(rot.surfaceTorque_Nm, mu * wl * r * std::sin(a), 1e-9 * mu * wl * r);
  // Drilling adds WOB below and the bit torque at the bottom.
  const auto drl = solveOp(w, op(OperationKind::Drilling, 20000.0, 1500.0));
  EXPECT_NEAR(drl.hookload_N, wl * std::cos(a) - 20000.0, tol);
  EXPECT_NEAR(drl.surfaceTorque_Nm, 1500.0 + mu * wl * r * std::sin(a), 1e-9 * wl * r);
}

// Weightless string around a bend under tension (capstan): T2 = T1 exp(mu |dtheta|), rotating
// torque mu r T |dtheta|; checked in a vertical plane and in a horizontal turn (3-D path).
TEST(WellCapstanWeightlessBend, TensionRatioAndTorqueMatchCapstan) {
  const double mu = 0.3, T1 = 100e3, r = 0.5 * 0.127;
  struct Case {
    const char* name;
    std::vector<StationDeg> survey;
    double turn_rad;
  };
  const std::vector<Case> cases = {
      {"build 0-90 deg", {{0, 0, 0}, {100, 0, 0}, {400, 90, 0}, {500, 90, 0}}, deg(90)},
      {"horizontal turn 0-120 deg azimuth",
       {{0, 90, 0}, {100, 90, 0}, {500, 90, 120}, {600, 90, 120}},
       deg(120)}};
  for (const Case& c : cases) {
    // Mud as dense as steel: no buoyed weight.
    well::Well w = simpleWell(c.survey, mu, 7850.0);
    ASSERT_EQ(weightOf(w), 0.0);
    const double overpull = -T1;  // a pull at the bit (negative WOB)
    const double tol = 1e-9 * T1;
    EXPECT_NEAR(solveOp(w, op(OperationKind::PickUp, overpull)).hookload_N,
                T1 * std::exp(mu * c.turn_rad), tol * std::exp(mu * c.turn_rad))
        << c.name;
    EXPECT_NEAR(solveOp(w, op(OperationKind::SlackOff, overpull)).hookload_N,
                T1 * std::exp(-mu * c.turn_rad), tol)
        << c.name;
    const auto rot = solveOp(w, op(OperationKind::RotatingOffBottom, overpull));
    EXPECT_NEAR(rot.hookload_N, T1, tol) << c.name;
    EXPECT_NEAR(rot.surfaceTorque_Nm, mu * r * T1 * c.turn_rad, 1e-9 * mu * r * T1) << c.name;
  }
}

// Constant-build section, tension-dominated (string on the high side), after Aadnoy,
// Fazaelizadeh & Hareland (2010). With N = F/R - w sin(theta) and ds = R dtheta the axial
// balance is linear in F:
//   F_top = F_bot e^{mu D} + w R / (1 + mu^2) [ (mu^2 - 1)(sin t_top - e^{mu D} sin t_bot)
//                                              - 2 mu (cos t_top - e^{mu D} cos t_bot) ],
// D = t_bot - t_top, hoisting; lowering with mu -> -mu.
double aadnoyBuild(double Fbot, double w, double R, double mu, double tTop, double tBot) {
  const double e = std::exp(mu * (tBot - tTop));
  return Fbot * e + w * R / (1 + mu * mu) *
                        ((mu * mu - 1) * (std::sin(tTop) - e * std::sin(tBot)) -
                         2 * mu * (std::cos(tTop) - e * std::cos(tBot)));
}

TEST(WellConstantBuildAadnoy, HoistingAndLoweringMatchClosedForm) {
  const double mu = 0.28, tTop = deg(20), tBot = deg(80), R = 200.0, Fbot = 250e3;
  const double L = R * (tBot - tTop);
  const well::Well w = simpleWell({{0, 20, 30}, {L, 80, 30}}, mu);
  const double wt = weightOf(w);
  ASSERT_GT(Fbot / R, wt) << "the case must stay tension-dominated";
  const auto up = solveOp(w, op(OperationKind::PickUp, -Fbot));
  const auto down = solveOp(w, op(OperationKind::SlackOff, -Fbot));
  const double hoist = aadnoyBuild(Fbot, wt, R, mu, tTop, tBot);
  const double lower = aadnoyBuild(Fbot, wt, R, -mu, tTop, tBot);
  EXPECT_NEAR(up.hookload_N, hoist, 1e-9 * hoist);
  EXPECT_NEAR(down.hookload_N, lower, 1e-9 * lower);
  EXPECT_GT(hoist, lower);
}

}  // namespace

namespace {

// Tripping and rotating together on a straight inclined string: the friction mu N keeps its
// magnitude and points against the slip velocity, so with v the trip speed and omega r the
// surface speed, hookload = w L (cos a + f_a mu sin a) and torque = f_t mu w L r sin a,
// f_a = v / sqrt(v^2 + (omega r)^2), f_t = omega r / sqrt(...). Tolerance 1e-9 relative.
TEST(WellTrippingRotatingVelocityRatio, FrictionSplitsByTheVelocityRatio) {
  const double a = deg(45), mu = 0.3, L = 1500.0, r = 0.5 * 0.127;
  const well::Well w = simpleWell({{0, 45, 0}, {L, 45, 0}}, mu);
  const double wl = well::buoyedWeight_N_m(w.stringComponents[0], w.mudDensity_kg_m3) * L;
  for (double v : {0.5, -0.5}) {
    well::Operation o = op(OperationKind::TrippingRotating);
    o.tripSpeed_m_s = v;
    o.rotarySpeed_rpm = 120;
    const double vt = 120 * 2 * kPi / 60 * r;
    const double fa = std::abs(v) / std::hypot(v, vt), ft = vt / std::hypot(v, vt);
    const auto res = solveOp(w, o);
    const double sign = v > 0 ? 1.0 : -1.0;  // pulling out adds friction to the hookload
    EXPECT_NEAR(res.hookload_N, wl * (std::cos(a) + sign * fa * mu * std::sin(a)), 1e-9 * wl);
    EXPECT_NEAR(res.surfaceTorque_Nm, ft * mu * wl * r * std::sin(a), 1e-9 * wl * r);
  }
}

}  // namespace
