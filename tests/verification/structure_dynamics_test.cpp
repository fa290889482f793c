// Verification of the time integrators, the contact law and the recursive solve
// (docs/physics.md sec. 2, 3, 9).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus::structure {
namespace {

using Kind = DofConstraint::Kind;

Scenario referenceScenario() {
  Scenario s =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  s.fluid.reset();
  s.operation.feedForce_N = 0;
  return s;
}

void fix(StructureModel& m, int node, std::initializer_list<int> dofs) {
  for (int d : dofs) m.constraints.push_back({node, d, Kind::Fixed, 0.0});
}

TEST(StructureVerification, UndampedFreeVibrationRhoInfOneEnergyDriftOver10Periods) {
  const Scenario s = referenceScenario();
  const DerivedQuantities d = derive(s);
  BeamSection sec = pipeSectionFromScenario(s, d);
  const double L = 2.0;
  StructureModel m = makeUniformChain(10, L, sec);
  m.gyroscopic = false;
  fix(m, 0, {kX, kY, kZ, kSlopeX, kSlopeY, kPhi});
  SolverOptions o;
  o.rhoInfinity = 1.0;  // no numerical dissipation
  StructureSolver solver(m, o);
  // Initial condition: the static shape under a tip load, released at rest.
  Eigen::VectorXd f = Eigen::VectorXd::Zero(m.dofs());
  f(6 * m.bitNode() + kY) = -100.0;
  f(6 * m.bitNode() + kX) = 50.0;
  solver.setExternalNodalLoads(f);
  ASSERT_TRUE(solver.settleStatic());
  solver.setExternalNodalLoads(Eigen::VectorXd::Zero(m.dofs()));
  solver.setState(0.0, solver.positions(), Eigen::VectorXd::Zero(m.dofs()));
  const double e0 = solver.kineticEnergy_J() + solver.strainEnergy_J();
  const double f1 = 1.875104069 * 1.875104069 / (2 * kPi * L * L) *
                    std::sqrt(sec.bendingStiffness_Nm2 / sec.massPerLength_kg_m);
  const double period = 1.0 / f1, dt = period / 100.0;
  double maxDrift = 0;
  for (int k = 0; k < 1000; ++k) {
    solver.advance(dt);
    const double e = solver.kineticEnergy_J() + solver.strainEnergy_J();
    maxDrift = std::max(maxDrift, std::abs(e - e0) / e0);
  }
  const double tolerance = 1e-3;  // 0.1 % over 10 periods
  EXPECT_LT(maxDrift, tolerance);
  std::printf("[measured] energy drift over 10 periods (rho_inf = 1): %.2e\n", maxDrift);
  EXPECT_GT(e0, 0.0);
}

// One node (mass m) hitting the wall at speed v: peak indentation of the Hertz impact,
// delta_max = (15 m v^2 / (16 E* sqrt(R)))^(2/5) (energy: m v^2/2 = 2/5 K delta^2.5, K = 4/3 E*
// sqrt R).
struct ImpactResult {
  double peakIndentation_m = 0;
  double restitution = 0;
};

ImpactResult runImpact(double damping_N_s_m3, double dt = 2e-7, double rhoInf = 1.0,
                       int impactSteps = 8, long long* impactRejections = nullptr) {
  const Scenario s = referenceScenario();
  const DerivedQuantities d = derive(s);
  StructureModel m;
  m.nodes = 1;
  m.nodalMasses.push_back({0, 5.0, 0.0});
  m.contact.clearance_m = d.section.radialClearance_m;
  m.contact.outerRadius_m = d.section.outerRadius_m;
  m.contact.holeRadius_m = d.section.holeRadius_m;
  m.contact.hertzStiffness_N_m1_5 = d.contact.hertzStiffness_N_m1_5;
  m.contact.damping_N_s_m3 = damping_N_s_m3;
  m.contact.frictionCoefficient = 0.0;
  m.gyroscopic = false;
  fix(m, 0, {kX, kZ, kSlopeX, kSlopeY, kPhi});
  SolverOptions o;
  o.rhoInfinity = rhoInf;
  o.impactStepsPerContact = impactSteps;
  StructureSolver solver(m, o);
  const double v = 0.2;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6), vel = Eigen::VectorXd::Zero(6);
  q(kY) = -m.contact.clearance_m + (dt > 1e-6 ? 1e-5 : 1e-7);
  vel(kY) = -v;
  solver.setState(0.0, q, vel);
  ImpactResult r;
  for (int k = 0; k < 20000; ++k) {
    solver.advance(dt);
    r.peakIndentation_m = std::max(r.peakIndentation_m, solver.contacts()[0].indentation_m);
    if (solver.positions()(kY) > -m.contact.clearance_m + 1e-7) break;  // left the wall
  }
  r.restitution = solver.velocities()(kY) / v;
  if (impactRejections) *impactRejections = solver.statistics().impactRejections;
  return r;
}

TEST(StructureVerification, SingleNodeHertzImpactPeakIndentation) {
  const Scenario s = referenceScenario();
  const DerivedQuantities d = derive(s);
  const double mass = 5.0, v = 0.2;
  const double exact =
      std::pow(15.0 * mass * v * v /
                   (16.0 * d.contact.effectiveModulus_Pa * std::sqrt(d.contact.equivalentRadius_m)),
               0.4);
  const ImpactResult r = runImpact(0.0);
  const double tolerance = 0.02;  // 2 %
  EXPECT_LT(std::abs(r.peakIndentation_m - exact) / exact, tolerance)
      << "peak " << r.peakIndentation_m << " Hertz " << exact;
  EXPECT_GT(r.restitution, 0.99);  // elastic Hertz: no loss
  std::printf("[measured] Hertz impact peak %.6e m vs %.6e m (rel. error %.2e), restitution %.5f\n",
              r.peakIndentation_m, exact, std::abs(r.peakIndentation_m - exact) / exact,
              r.restitution);
}

TEST(StructureVerification, HertzImpactRestitutionFallsWithIndentationDamping) {
  const ImpactResult r0 = runImpact(0.0), r1 = runImpact(1e14), r2 = runImpact(1e15);
  EXPECT_GT(r0.restitution, r1.restitution);
  EXPECT_GT(r1.restitution, r2.restitution);
  EXPECT_GT(r2.restitution, 0.0);
  EXPECT_LT(r2.peakIndentation_m, r0.peakIndentation_m);
  std::printf("[measured] restitution C=0: %.4f, C=1e14: %.4f, C=1e15: %.4f\n", r0.restitution,
              r1.restitution, r2.restitution);
}

// Step control around contact events: with a coupling step (0.2 ms) of the order of the Hertz
// contact duration (2.94 delta_max / v = 0.47 ms here), the solver redoes the impact step with
// substeps of 1/8 of the contact duration, so the numerical dissipation of rho_inf = 0.8 does not
// eat the rebound: restitution within 2 % of the elastic 1, against a clearly lower value without.
TEST(StructureVerification, ImpactStepControlResolvesHertzContactDuration) {
  long long rejections = 0, none = 0;
  const ImpactResult controlled = runImpact(0.0, 2e-4, 0.8, 8, &rejections);
  const ImpactResult coarse = runImpact(0.0, 2e-4, 0.8, 0, &none);
  EXPECT_GT(rejections, 0);
  EXPECT_EQ(none, 0);
  EXPECT_NEAR(controlled.restitution, 1.0, 0.02);
  EXPECT_LT(coarse.restitution, controlled.restitution - 0.02);
  std::printf(
      "[measured] impact at 0.2 ms coupling steps, rho_inf 0.8: restitution %.4f with control "
      "(%lld step "
      "reductions), %.4f without\n",
      controlled.restitution, rejections, coarse.restitution);
}

// Dry horizontal string rotating on the low side (docs/physics.md sec. 9, quasi-static sliding):
// the friction force mu f_n and the normal force balance the weight, so the contact climbs to
// atan(mu) in the direction of rotation and the torque is w L R2 mu / sqrt(1 + mu^2).
struct RotatingResult {
  double frictionTorque_Nm = 0, deviation_deg = 0, contactForce_N = 0, endReactions_N = 0;
};

RotatingResult runRotating(LateralSupport ends, int elements, double endTime_s) {
  Scenario s = referenceScenario();
  s.string.elements = elements;
  s.operation.rotarySpeed_rpm = 60;
  s.operation.rampTime_s = 0.2;
  s.boundary.topLateral = ends;
  s.boundary.bitLateral = ends;
  const DerivedQuantities d = derive(s);
  StructureModel m = structureModelFromScenario(s, d);
  StructureSolver solver(m, solverOptionsFromScenario(s));
  EXPECT_TRUE(solver.settleStatic());
  const double dt = 1e-3;
  RotatingResult r;
  int samples = 0;
  const double averageFrom = endTime_s - 0.3;
  while (solver.time_s() < endTime_s - 1e-9) {
    solver.advance(dt);
    if (solver.time_s() < averageFrom) continue;
    ++samples;
    r.frictionTorque_Nm += solver.frictionTorque_Nm();
    r.contactForce_N += solver.totalContactForce_N();
    double dev = 0;
    int inContact = 0;
    for (const NodeContact& c : solver.contacts())
      if (c.inContact) {
        dev += c.contactAngle_rad;
        ++inContact;
      }
    r.deviation_deg += inContact ? dev / inContact * 180.0 / kPi : 0.0;
    // Vertical reactions of the end supports (the multipliers of the y constraints, upward > 0).
    double ry = 0;
    const std::vector<int>& fixedDofs = solver.constrainedDofIndices();
    for (std::size_t k = 0; k < fixedDofs.size(); ++k)
      if (fixedDofs[k] % 6 == kY) ry += solver.constraintReactions()(static_cast<Eigen::Index>(k));
    r.endReactions_N += ry;
  }
  r.frictionTorque_Nm /= samples;
  r.contactForce_N /= samples;
  r.deviation_deg /= samples;
  r.endReactions_N /= samples;
  return r;
}

TEST(StructureVerification, DryHorizontalFreeEndsSlidingTorqueAndDeviationAtanMu) {
  const Scenario s = referenceScenario();
  const DerivedQuantities d = derive(s);
  const double mu = s.contact.frictionCoefficient;
  const RotatingResult r = runRotating(LateralSupport::Free, 40, 1.0);
  const double exactTorque = d.slidingSoftStringTorque_Nm;  // w L R2 mu / sqrt(1 + mu^2)
  const double exactDeviation = std::atan(mu) * 180.0 / kPi;
  EXPECT_LT(std::abs(r.frictionTorque_Nm - exactTorque) / exactTorque, 0.03)  // 3 %
      << "torque " << r.frictionTorque_Nm << " vs " << exactTorque;
  EXPECT_LT(std::abs(r.deviation_deg - exactDeviation), 1.0)  // 1 degree
      << "deviation " << r.deviation_deg << " vs " << exactDeviation;
  std::printf(
      "[measured] free ends: torque %.4f N m vs %.4f (rel. %.2e), deviation %.3f deg vs %.3f\n",
      r.frictionTorque_Nm, exactTorque, std::abs(r.frictionTorque_Nm - exactTorque) / exactTorque,
      r.deviation_deg, exactDeviation);
}

// With the study's centred ends, the end spans lift off the wall: near each support the string
// rises from the low side to the hole axis over a span set by EI, w and the clearance, and the
// supports carry that part of the weight instead of the wall. The friction torque falls with the
// wall's share of the weight: T = mu R2 (w L - R_ends) / sqrt(1 + mu^2), R_ends the vertical
// support reactions (Lagrange multipliers).
TEST(StructureVerification, DryHorizontalCentredEndsLiftOffLowersTorque) {
  const Scenario s = referenceScenario();
  const DerivedQuantities d = derive(s);
  const double mu = s.contact.frictionCoefficient, R2 = d.section.outerRadius_m;
  const double wL = d.buoyedWeightPerLength_N_m * s.string.length_m;
  const RotatingResult free = runRotating(LateralSupport::Free, 40, 1.0);
  const RotatingResult centred = runRotating(LateralSupport::Centred, 40, 1.0);
  EXPECT_LT(centred.frictionTorque_Nm, 0.97 * free.frictionTorque_Nm);
  EXPECT_GT(centred.endReactions_N, 0.02 * wL);
  const double expected = mu * R2 * (wL - centred.endReactions_N) / std::sqrt(1 + mu * mu);
  EXPECT_LT(std::abs(centred.frictionTorque_Nm - expected) / expected, 0.03)  // 3 %
      << "torque " << centred.frictionTorque_Nm << " vs " << expected;
  std::printf(
      "[measured] centred ends: torque %.4f N m (free ends %.4f), end reactions %.1f N of wL %.1f "
      "N, "
      "mu R2 (wL - R)/sqrt(1+mu^2) = %.4f N m\n",
      centred.frictionTorque_Nm, free.frictionTorque_Nm, centred.endReactions_N, wL, expected);
}

// The recursive (block Thomas) and the sparse (UMFPACK) paths solve the same tangent system.
TEST(StructureVerification, RecursiveAndSparsePathsGiveTheSameStep) {
  Scenario s = referenceScenario();
  s.string.elements = 40;
  s.operation.rotarySpeed_rpm = 120;
  s.operation.feedForce_N = 2000;
  s.boundary.topLateral = LateralSupport::Centred;
  s.boundary.bitLateral = LateralSupport::Free;
  const DerivedQuantities d = derive(s);
  const StructureModel m = structureModelFromScenario(s, d);
  SolverOptions rec = solverOptionsFromScenario(s), sp = rec;
  rec.linearSolver = LinearSolverPath::Recursive;
  sp.linearSolver = LinearSolverPath::Sparse;
  StructureSolver a(m, rec);
  ASSERT_TRUE(a.settleStatic());
  for (int k = 0; k < 100; ++k) a.advance(1e-3);  // spinning, in contact with friction
  StructureSolver b(m, sp);
  b.setState(a.time_s(), a.positions(), a.velocities());
  a.setState(a.time_s(), a.positions(), a.velocities());
  const Eigen::VectorXd q0 = a.positions();

  // Same linear system: the non-symmetric effective tangent (friction) and a right-hand side.
  const BlockTridiagonal tangent = a.effectiveTangent(1e-3);
  Eigen::VectorXd rhs(m.dofs());
  for (int j = 0; j < m.dofs(); ++j) rhs(j) = std::sin(0.37 * j + 1.0);
  const Eigen::VectorXd xr = solveRecursive(tangent, rhs);
  const Eigen::VectorXd xs = solveSparse(tangent.toSparse(), rhs);
  EXPECT_LT((xr - xs).norm() / xs.norm(), 1e-12);
  const Eigen::MatrixXd dense = Eigen::MatrixXd(tangent.toSparse());
  EXPECT_GT((dense - dense.transpose()).norm(), 1e-6 * dense.norm())
      << "friction makes it non-symmetric";

  // Same time step.
  a.advance(1e-3);
  b.advance(1e-3);
  const Eigen::VectorXd da = a.positions() - q0, db = b.positions() - q0;
  const double tolerance = 1e-10;  // relative
  EXPECT_LT((da - db).norm() / da.norm(), tolerance);
  std::printf("[measured] recursive vs sparse: linear solve %.2e, step %.2e (relative)\n",
              (xr - xs).norm() / xs.norm(), (da - db).norm() / da.norm());
  EXPECT_LT(std::abs(a.frictionTorque_Nm() - b.frictionTorque_Nm()),
            tolerance * std::abs(a.frictionTorque_Nm()) + 1e-12);
}

TEST(StructureUnit, BlockThomasSolvesRandomBlockTridiagonal) {
  BlockTridiagonal t(7);
  unsigned seed = 12345;
  auto rnd = [&seed]() {
    seed = seed * 1103515245u + 12345u;
    return static_cast<double>((seed >> 8) % 1000) / 1000.0 - 0.5;
  };
  for (int i = 0; i < 7; ++i)
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c) {
        t.diag[i](r, c) = rnd() + (r == c ? 10.0 : 0.0);
        if (i < 6) {
          t.upper[i](r, c) = rnd();
          t.lower[i](r, c) = rnd();
        }
      }
  Eigen::VectorXd b(42);
  for (int j = 0; j < 42; ++j) b(j) = rnd();
  const Eigen::VectorXd x = solveRecursive(t, b);
  EXPECT_LT((t.multiply(x) - b).norm(), 1e-12 * b.norm());
  const Eigen::VectorXd xd = Eigen::MatrixXd(t.toSparse()).lu().solve(b);
  EXPECT_LT((x - xd).norm(), 1e-12 * xd.norm());
}

}  // namespace
}  // namespace annulus::structure

namespace annulus::structure {
namespace {

TEST(StructureUnit, ContactJacobianMatchesCentralDifferences) {
  ContactLaw law;
  law.clearance_m = 0.0025;
  law.outerRadius_m = 0.0355;
  law.holeRadius_m = 0.038;
  law.hertzStiffness_N_m1_5 = 4.4e10;
  law.damping_N_s_m3 = 1e13;
  law.frictionCoefficient = 0.36;
  law.slipRegularisation_m_s = 0.01;
  Vector6 q = Vector6::Zero(), v = Vector6::Zero();
  q(kX) = -0.0011;
  q(kY) = -std::sqrt(0.0025 * 0.0025 - 0.0011 * 0.0011) - 2e-6;
  v << 0.003, -0.002, 0.004, 0.0, 0.0, 2.0;
  Matrix6 dq, dv;
  contactForceJacobian(law, q, v, dq, dv);
  for (int k : {int(kX), int(kY)}) {
    const double h = 1e-10;
    Vector6 qp = q, qm = q;
    qp(k) += h;
    qm(k) -= h;
    const Vector6 fd = (contactForce(law, qp, v) - contactForce(law, qm, v)) / (2 * h);
    EXPECT_LT((fd - dq.col(k)).norm(), 1e-5 * dq.col(k).norm() + 1e-3) << "dq column " << k;
  }
  for (int k : {int(kX), int(kY), int(kZ), int(kPhi)}) {
    const double h = 1e-7;
    Vector6 vp = v, vm = v;
    vp(k) += h;
    vm(k) -= h;
    const Vector6 fd = (contactForce(law, q, vp) - contactForce(law, q, vm)) / (2 * h);
    EXPECT_LT((fd - dv.col(k)).norm(), 1e-5 * dv.col(k).norm() + 1e-6) << "dv column " << k;
  }
}

}  // namespace
}  // namespace annulus::structure
