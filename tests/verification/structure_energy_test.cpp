// Energy balance of the drill-string solver (issue: "drive work = wall-friction dissipation +
// viscous dissipation + change in kinetic energy, within 2%"): the works of every force on the
// string, integrated step by step (StructureSolver::energyAudit), against the change in stored
// energy. What is left (the residual) is the time integration's own loss or gain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {
namespace {

Scenario benchmark(int elements) {
  Scenario s =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  s.string.elements = elements;
  return s;
}

void print(const char* name, const EnergyAudit& a) {
  std::printf(
      "[measured] %s over %.3f s: drive %.3f J, wall friction %.3f J, bit %.3f J, wall normal %.4f "
      "J, "
      "damping %.4f J, gravity %.4f J, external %.4f J; dKE %.4f J, dU %.4f J; residual %.3g J\n",
      name, a.duration_s, a.drive_J, a.wallFriction_J, a.bit_J, a.wallNormal_J, a.damping_J,
      a.gravity_J, a.externalLoads_J, a.kinetic_J - a.kineticStart_J, a.strain_J - a.strainStart_J,
      a.residual_J());
}

// The benchmark string (horizontal, 600 rpm after the 0.2 s ramp, fluid as buoyancy + added
// mass) lying on the low side: over 0.3-0.5 s the top drive's work goes into wall friction and
// the bit, and the string's kinetic energy. Tolerance: the 2% of the drive work. The wall
// friction work must also equal the friction torque times the spin rate (the summary's SFED
// measure) within 2%, and the bit's work T_bit * omega_bit * t.
TEST(StructureEnergyVerification,
     SteadyRotationOnTheWallDriveWorkBalancesFrictionBitAndKineticEnergyWithin2Percent) {
  const Scenario s = benchmark(40);
  StructureSolver solver(structureModelFromScenario(s, derive(s)), solverOptionsFromScenario(s));
  ASSERT_TRUE(solver.settleStatic());
  while (solver.time_s() < 0.3 - 1e-9) solver.advance(1e-3);
  solver.resetEnergyAudit();
  double frictionByTorque_J = 0, bitByTorque_J = 0;
  const int drive = solver.model().driveNode, bit = solver.model().bitNode();
  double pf0 = solver.frictionTorque_Nm() * solver.spinRate_rad_s(drive);
  double pb0 = solver.bitTorque_Nm() * solver.spinRate_rad_s(bit);
  while (solver.time_s() < 0.5 - 1e-9) {
    solver.advance(1e-3);
    const double pf1 = solver.frictionTorque_Nm() * solver.spinRate_rad_s(drive);
    const double pb1 = solver.bitTorque_Nm() * solver.spinRate_rad_s(bit);
    frictionByTorque_J += 0.5e-3 * (pf0 + pf1);
    bitByTorque_J += 0.5e-3 * (pb0 + pb1);
    pf0 = pf1;
    pb0 = pb1;
  }
  const EnergyAudit a = solver.energyAudit();
  print("steady rotation", a);
  ASSERT_GT(a.drive_J, 100.0);
  EXPECT_LT(std::abs(a.residual_J()), 0.02 * a.drive_J);
  EXPECT_LT(a.wallFriction_J, 0.0);
  EXPECT_LT(a.bit_J, 0.0);
  // The friction torque is a moment about the hole axis; the pipe's own spin slides at R2 omega
  // plus the (small) whirl: the two measures agree to the whirl's share.
  EXPECT_NEAR(-a.wallFriction_J, frictionByTorque_J, 0.02 * frictionByTorque_J);
  EXPECT_NEAR(-a.bit_J, bitByTorque_J, 0.02 * bitByTorque_J);
}

// No drive, no friction: the string released from the hole axis falls onto the wall and bounces
// on the Hertz contact (impact step control on). Gravity's work goes into kinetic, strain and
// contact energy and the contact's damping. Generalised-alpha with rho_inf < 1 damps what the
// impacts put into the modes the step does not resolve, so the balance is checked where that
// numerical damping is off (rho_inf = 1) or the step resolves them (0.1 ms): within 2% of the
// gravity work. At the default (rho_inf 0.8, 1 ms) the residual must be a loss, never a gain.
TEST(StructureEnergyVerification,
     StringDroppedOntoTheWallGravityWorkBalancesThroughTheImpactsWithin2Percent) {
  Scenario s = benchmark(20);
  s.operation.rotarySpeed_rpm = 0.0;
  s.operation.feedForce_N = 0.0;
  s.contact.frictionCoefficient = 0.0;
  s.contact.bitFrictionCoefficient = 0.0;
  struct Case {
    double rhoInf, step_s;
    bool balanced;
  };
  for (const Case c : {Case{1.0, 1e-3, true}, Case{0.8, 1e-4, true}, Case{0.8, 1e-3, false}}) {
    SolverOptions o = solverOptionsFromScenario(s);
    o.rhoInfinity = c.rhoInf;
    StructureSolver solver(structureModelFromScenario(s, derive(s)), o);
    solver.resetEnergyAudit();
    int maxContacts = 0;
    while (solver.time_s() < 0.15 - 1e-9) {
      solver.advance(c.step_s);
      int n = 0;
      for (const NodeContact& nc : solver.contacts()) n += nc.inContact ? 1 : 0;
      maxContacts = std::max(maxContacts, n);
    }
    const EnergyAudit a = solver.energyAudit();
    char name[96];
    std::snprintf(name, sizeof name,
                  "drop onto the wall, rho_inf %.1f, step %.0e s (residual %.2f%% of gravity work)",
                  c.rhoInf, c.step_s, 100.0 * a.residual_J() / a.gravity_J);
    print(name, a);
    ASSERT_GT(maxContacts, 0) << "the string never reached the wall";
    ASSERT_GT(a.gravity_J, 0.0);
    EXPECT_LT(a.wallNormal_J, 0.0);  // the Hertz force takes energy out through its damping
    if (c.balanced)
      EXPECT_LT(std::abs(a.residual_J()), 0.02 * a.gravity_J) << name;
    else
      EXPECT_LT(a.residual_J(), 0.0) << name;  // numerical damping: a loss
  }
}

// The extra nodal damping the coupled solver uses for a film (setNodalLateralDamping): a 2x2
// matrix that damps only y leaves the x motion exactly as without it, takes energy out of y, and
// its work is in the audit (balance within 1% of the damped energy, rho_inf = 1).
TEST(StructureEnergyVerification, NodalLateralDampingActsOnlyInItsDirectionAndItsWorkIsAudited) {
  Scenario s = benchmark(16);
  s.string.length_m = 4.0;
  s.well.inclination_deg = 0.0;  // vertical: no lateral weight
  s.operation.rotarySpeed_rpm = 0.0;
  s.operation.feedForce_N = 0.0;
  s.contact.frictionCoefficient = 0.0;
  s.contact.bitFrictionCoefficient = 0.0;
  SolverOptions o = solverOptionsFromScenario(s);
  o.rhoInfinity = 1.0;
  auto run = [&](bool damped, EnergyAudit* audit) {
    StructureSolver solver(structureModelFromScenario(s, derive(s)), o);
    const StructureModel& m = solver.model();
    Eigen::VectorXd q = solver.positions(), v = Eigen::VectorXd::Zero(q.size());
    for (int i = 0; i < m.nodes;
         ++i) {  // first pinned-pinned shape, 5 mm/s at mid-span (no wall contact)
      const double z = m.length_m() * i / (m.nodes - 1);
      v(6 * i + kX) = v(6 * i + kY) = 0.005 * std::sin(kPi * z / m.length_m());
      v(6 * i + kSlopeX) = v(6 * i + kSlopeY) =
          0.005 * kPi / m.length_m() * std::cos(kPi * z / m.length_m());
    }
    solver.setState(0.0, q, v);
    if (damped) {
      Eigen::Matrix2d d;
      d << 0.0, 0.0, 0.0, 2.0e4 * m.length_m() / (m.nodes - 1);  // 2e4 N s/m per metre, y only
      solver.setNodalLateralDamping(
          std::vector<Eigen::Matrix2d>(static_cast<std::size_t>(m.nodes), d));
    }
    solver.resetEnergyAudit();
    std::vector<Eigen::Vector2d> mid;
    while (solver.time_s() < 0.05 - 1e-9) {
      solver.advance(1e-4);
      const int c = m.nodes / 2;
      mid.emplace_back(solver.positions()(6 * c + kX), solver.positions()(6 * c + kY));
    }
    if (audit) *audit = solver.energyAudit();
    return mid;
  };
  EnergyAudit a;
  const auto free = run(false, nullptr), damped = run(true, &a);
  double xDiff = 0, yFree = 0, yDamped = 0;
  for (std::size_t i = 0; i < free.size(); ++i) {
    xDiff = std::max(xDiff, std::abs(free[i].x() - damped[i].x()));
    if (i + 1 > free.size() / 2) {  // the second half
      yFree = std::max(yFree, std::abs(free[i].y()));
      yDamped = std::max(yDamped, std::abs(damped[i].y()));
    }
  }
  print("nodal damping in y", a);
  std::printf("[measured] x differs by %.3g m; late y amplitude %.3g m free, %.3g m damped\n",
              xDiff, yFree, yDamped);
  EXPECT_LT(xDiff, 1e-12);
  EXPECT_EQ(a.wallNormal_J, 0.0);  // never at the wall
  EXPECT_LT(yDamped, 0.5 * yFree);
  ASSERT_LT(a.damping_J, 0.0);
  EXPECT_LT(std::abs(a.residual_J()), 0.01 * std::abs(a.damping_J));
}

}  // namespace
}  // namespace annulus::structure
