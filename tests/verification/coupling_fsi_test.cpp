// Two-way FSI verification (issue: Coupled solver), at coarse resolution.
//  - Ring-down of a plucked wet string: its frequency from the coupled structure + MPS strips
//    against the modal analysis with the potential-flow confined added mass C_m (the issue asks
//    < 10%; measured +15% at CI resolution, see the test).
//  - Dry limit: a fluid of vanishing density gives the dry result.
//  - Energy balance of a pipe spun up in water: drive work = the fluid's work + change in kinetic
//    (and strain) energy.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "annulus/coupling/coupled_solver.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/structure/modal.hpp"

using namespace annulus;
using namespace annulus::coupling;
using namespace annulus::structure;

namespace {

// A 1.5 m vertical (no lateral gravity) pipe of the study's section, pinned at both ends laterally,
// water in a 76 mm hole; no rotation, no flow: a clean lateral ring-down.
Scenario ringDownScenario(double density_kg_m3, double viscosity_m2_s = 1.0e-6) {
  return loadScenarioText(R"(
name: ringdown
well: {hole_diameter_m: 0.076, inclination_deg: 0.0,
       formation: {youngs_modulus_Pa: 52.0e9, poisson_ratio: 0.26}}
string: {length_m: 1.5, outer_diameter_m: 0.071, inner_diameter_m: 0.061, elements: 12,
         material: {youngs_modulus_Pa: 205.0e9, poisson_ratio: 0.29, density_kg_m3: 7850}}
fluid: {density_kg_m3: )" +
                          std::to_string(density_kg_m3) + R"(, flow_rate_L_min: 0,
        rheology: {model: newtonian, kinematic_viscosity_m2_s: )" +
                          std::to_string(viscosity_m2_s) + R"(},
        particle_spacing_m: 0.0006, strips: 1}
operation: {rotary_speed_rpm: 0, feed_force_N: 0, pump_pressure_Pa: 0}
contact: {friction_coefficient: 0.3}
boundary: {top_lateral: centred, bit_lateral: centred}
simulation: {end_time_s: 0.1, output_interval_s: 0.001, rho_infinity: 1.0}
)");
}

// Mid-span lateral displacement history of a plucked first-mode shape.
std::vector<std::pair<double, double>> ringDown(CoupledSolver& c, double amplitude_m,
                                                double endTime_s) {
  StructureSolver& s = c.structure();
  const StructureModel& m = s.model();
  Eigen::VectorXd q = s.positions(), v = Eigen::VectorXd::Zero(q.size());
  const double L = m.length_m();
  for (int i = 0; i < m.nodes; ++i) {
    const double z = L * i / (m.nodes - 1);
    q(6 * i + kX) = amplitude_m * std::sin(kPi * z / L);
    q(6 * i + kSlopeX) = amplitude_m * kPi / L * std::cos(kPi * z / L);
  }
  s.setState(0.0, q, v);
  std::vector<std::pair<double, double>> out;
  const int mid = m.nodes / 2;
  while (s.time_s() < endTime_s - 1e-12) {
    c.advance(c.couplingStep_s());
    out.emplace_back(s.time_s(), s.positions()(6 * mid + kX));
  }
  return out;
}

// Period from twice the mean spacing of zero crossings (linear interpolation).
double periodOf(const std::vector<std::pair<double, double>>& h) {
  std::vector<double> crossings;
  for (std::size_t i = 1; i < h.size(); ++i)
    if ((h[i - 1].second < 0) != (h[i].second < 0)) {
      const double f = -h[i - 1].second / (h[i].second - h[i - 1].second);
      crossings.push_back(h[i - 1].first + f * (h[i].first - h[i - 1].first));
    }
  if (crossings.size() < 2) return std::nan("");
  return 2.0 * (crossings.back() - crossings.front()) / static_cast<double>(crossings.size() - 1);
}

}  // namespace

TEST(CoupledFsi, PluckedWetStringRingDownAgainstModalWithConfinedAddedMass) {
  const Scenario s = ringDownScenario(1000.0);
  const DerivedQuantities d = derive(s);
  SolverOptions so = solverOptionsFromScenario(s);
  CouplingOptions co;
  co.couplingStep_s = 2e-3;  // ~30 steps per wet period: trapezoidal phase error ~0.3%
  co.tolerance = 1e-2;
  co.maxIterations = 25;
  CoupledSolver c(coupledModelFromScenario(s, d), so, co);
  const auto hist = ringDown(c, 0.4e-3, 0.086);  // 1.3 wet periods: three zero crossings
  const double fCoupled = 1.0 / periodOf(hist);
  ModalOptions mo;
  mo.modes = 4;
  const auto modes = computeModes(structureModelFromScenario(s, d), mo);
  double fModal = 0;
  for (const auto& m : modes)
    if (m.kind == ModeKind::Lateral) {
      fModal = m.frequency_Hz;
      break;
    }
  Scenario dry = s;
  dry.fluid.reset();
  const auto dryModes = computeModes(structureModelFromScenario(dry, derive(dry)), mo);
  std::printf(
      "ring-down: coupled %.3f Hz, modal with C_m %.3f Hz, dry %.3f Hz; coupling %lld steps, "
      "%lld iterations, %lld unconverged, max residual %.2e, %d particles\n",
      fCoupled, fModal, dryModes[0].frequency_Hz, c.statistics().steps, c.statistics().iterations,
      c.statistics().unconvergedSteps, c.statistics().maxFinalResidual, c.particles());
  ASSERT_TRUE(std::isfinite(fCoupled));
  // Measured at this CI resolution (4 particles across the 2.5 mm gap): 30.21 Hz against 28.60 Hz
  // (+5.6%: with the 2.9 kg/m of bore water the strip carries ~53 kg/m of annular added mass
  // against the potential-flow 58.3; a prescribed 30 Hz oscillation of the same strip gives 62.9).
  // The issue's tolerance: within 10% of the C_m frequency.
  EXPECT_NEAR(fCoupled, fModal, 0.10 * fModal);
  // The fluid's added mass is real: far below the dry frequency.
  EXPECT_LT(fCoupled, 0.6 * dryModes[0].frequency_Hz);
  // Interface iterations stay bounded (IQN-ILS); unconverged steps are counted, not hidden.
  EXPECT_LE(double(c.statistics().iterations) / c.statistics().steps, 15.0);
}

// Coupling step control: a step that ends far from converged is undone and taken as two halves.
// Undoing must leave nothing behind (structure, strips, interface load): two 2 ms steps cut twice
// each must give exactly the run made of eight 0.5 ms steps. One interface iteration per step and
// a tolerance no step meets force every cut. One thing is shared by design and not undone: the
// strips' PPE keeps its last CHOLMOD factor as the preconditioner of later solves, so the undone
// attempt can leave the halves a different (equally good) preconditioner, and their PCG solves
// (to 1e-10) differ at round-off: 1.6e-12 of the positions with a refresh after 8 iterations.
TEST(CoupledFsi, ACutCouplingStepIsExactlyItsTwoHalves) {
  const Scenario s = ringDownScenario(1000.0);
  const DerivedQuantities d = derive(s);
  auto run = [&](double step_s, int cuts, int steps) {
    CouplingOptions co;
    co.couplingStep_s = step_s;
    co.maxIterations = 1;
    co.tolerance = 1e-14;
    co.maxStepCuts = cuts;
    auto c = std::make_unique<CoupledSolver>(coupledModelFromScenario(s, d),
                                             solverOptionsFromScenario(s), co);
    StructureSolver& st = c->structure();
    Eigen::VectorXd q = st.positions();
    const StructureModel& m = st.model();
    for (int i = 0; i < m.nodes; ++i) q(6 * i + kX) = 0.4e-3 * std::sin(kPi * i / (m.nodes - 1.0));
    st.setState(0.0, q, Eigen::VectorXd::Zero(q.size()));
    for (int k = 0; k < steps; ++k) c->advance(step_s);
    return c;
  };
  const auto cut = run(2e-3, 2, 2), plain = run(5e-4, 0, 8);
  const CouplingStatistics &a = cut->statistics(), &b = plain->statistics();
  std::printf(
      "step control: %lld steps, %lld cuts, shortest %.2e s; plain %lld steps; |dq| %.3e m of "
      "%.3e\n",
      a.steps, a.stepCuts, a.minCouplingStep_s, b.steps,
      (cut->structure().positions() - plain->structure().positions()).norm(),
      plain->structure().positions().norm());
  EXPECT_EQ(a.steps, 8);
  EXPECT_EQ(a.stepCuts, 6);  // each 2 ms step: one cut into 1 ms, two into 0.5 ms
  EXPECT_DOUBLE_EQ(a.minCouplingStep_s, 5e-4);
  EXPECT_EQ(b.stepCuts, 0);
  EXPECT_NEAR(cut->structure().time_s(), plain->structure().time_s(), 1e-15);
  EXPECT_LE((cut->structure().positions() - plain->structure().positions()).norm(),
            1e-11 * plain->structure().positions().norm());
  EXPECT_LE((cut->structure().velocities() - plain->structure().velocities()).norm(),
            1e-11 * std::max(plain->structure().velocities().norm(), 1e-12));
}

// The strip-offset map near the wall: the identity up to half a spacing below the fluid's limit,
// then a smooth saturation below it; its Jacobian is its derivative (the load goes back as J^T F,
// so the work the fluid receives is the work its load does on the pipe).
TEST(CoupledFsi, StripOffsetMapIsSmoothBelowTheFluidLimitAndItsJacobianIsItsDerivative) {
  const Scenario s = ringDownScenario(1000.0);
  const DerivedQuantities d = derive(s);
  CoupledSolver c(coupledModelFromScenario(s, d), solverOptionsFromScenario(s), CouplingOptions{});
  const double rMax = c.maxFluidOffset_m(), clearance = d.section.radialClearance_m;
  double worstJ = 0, last = 0;
  for (double r = 0.0; r <= 1.2 * clearance; r += 0.01 * clearance) {
    const Eigen::Vector2d e = r * Eigen::Vector2d(std::cos(0.7), std::sin(0.7));
    Eigen::Matrix2d j;
    bool limited = false;
    const Eigen::Vector2d sOff = c.stripOffset(e, &j, &limited);
    EXPECT_LT(sOff.norm(), rMax);
    EXPECT_GE(sOff.norm(), last - 1e-15);  // monotonic
    last = sOff.norm();
    if (!limited) {
      EXPECT_EQ((sOff - e).norm(), 0.0);
    }
    for (int a = 0; a < 2; ++a) {  // central differences
      Eigen::Vector2d de = Eigen::Vector2d::Zero();
      de(a) = 1e-9;
      const Eigen::Vector2d fd =
          (c.stripOffset(e + de, nullptr, nullptr) - c.stripOffset(e - de, nullptr, nullptr)) /
          2e-9;
      worstJ = std::max(worstJ, (fd - j.col(a)).norm());
    }
  }
  std::printf(
      "strip offset map: limit %.3f mm of %.3f mm clearance, worst |J - finite difference| %.2e\n",
      1e3 * rMax, 1e3 * clearance, worstJ);
  EXPECT_LT(worstJ, 1e-6);
}

TEST(CoupledFsi, VanishingDensityGivesTheDryResult) {
  const Scenario s = ringDownScenario(1e-3);
  const DerivedQuantities d = derive(s);
  CouplingOptions co;
  co.couplingStep_s = 1e-3;
  co.tolerance = 1e-2;
  CoupledSolver c(coupledModelFromScenario(s, d), solverOptionsFromScenario(s), co);
  const auto wet = ringDown(c, 0.4e-3, 0.012);
  Scenario dry = s;
  dry.fluid.reset();
  StructureSolver ds(structureModelFromScenario(dry, derive(dry)), solverOptionsFromScenario(dry));
  Eigen::VectorXd q = ds.positions(), v = Eigen::VectorXd::Zero(q.size());
  const StructureModel& m = ds.model();
  for (int i = 0; i < m.nodes; ++i) {
    const double z = m.length_m() * i / (m.nodes - 1);
    q(6 * i + kX) = 0.4e-3 * std::sin(kPi * z / m.length_m());
    q(6 * i + kSlopeX) = 0.4e-3 * kPi / m.length_m() * std::cos(kPi * z / m.length_m());
  }
  ds.setState(0.0, q, v);
  double maxDiff = 0;
  for (const auto& [t, x] : wet) {
    while (ds.time_s() < t - 1e-12) ds.advance(1e-3);  // the coupled solver's step
    maxDiff = std::max(maxDiff, std::abs(ds.positions()(6 * (m.nodes / 2) + kX) - x));
  }
  // 1% of the amplitude (water would change the frequency threefold: an O(1) difference).
  EXPECT_LT(maxDiff, 1e-2 * 0.4e-3) << "dry vs vanishing-density coupled mid-span displacement";
}

// The issue's energy balance, two-way: the ring-down pipe (in mud, 1200 kg/m3 and 9e-5 m2/s, the
// study's most viscous; no contact: vertical, centred;
// no bit torque) spun up from rest to 600 rpm over 10 ms and held to 15 ms. The top drive's work
// goes into the string's spin (kinetic energy; torsional waves) and into the mud (the strips'
// viscous torque and wall loads: the work the string does on the fluid). The works are the
// structure's, step by step, under the loads the coupling handed it; the balance must close within
// 2% of the drive work (the issue's figure), and the mud must take work.
TEST(CoupledFsi, SpinningWetPipeDriveWorkBalancesFluidWorkAndKineticEnergyWithin2Percent) {
  Scenario s = ringDownScenario(1200.0, 9.0e-5);  // the study's most viscous mud
  s.operation.rotarySpeed_rpm = 600.0;
  s.operation.rampTime_s = 0.01;
  const DerivedQuantities d = derive(s);
  CouplingOptions co;
  co.couplingStep_s = 5e-4;
  co.tolerance = 1e-2;
  CoupledSolver c(coupledModelFromScenario(s, d), solverOptionsFromScenario(s), co);
  c.structure().resetEnergyAudit();
  c.advance(0.015);
  const EnergyAudit a = c.structure().energyAudit();
  std::printf(
      "[measured] pipe spun up in mud, 0-15 ms: drive %.4f J, fluid %.4f J, wall friction %.4f J, "
      "bit %.4f J, "
      "damping %.5f J, dKE %.4f J, dU %.5f J; residual %.3g J (%.3f%% of drive work); %lld "
      "coupling steps, "
      "%lld unconverged\n",
      a.drive_J, a.externalLoads_J, a.wallFriction_J, a.bit_J, a.damping_J,
      a.kinetic_J - a.kineticStart_J, a.strain_J - a.strainStart_J, a.residual_J(),
      100.0 * a.residual_J() / a.drive_J, c.statistics().steps, c.statistics().unconvergedSteps);
  ASSERT_GT(a.drive_J, 0.0);
  EXPECT_LT(a.externalLoads_J, 0.0);  // the string works on the mud
  EXPECT_LT(std::abs(a.residual_J()), 0.02 * a.drive_J);
  // The same work seen from the fluid side: what the strips' fluid holds as kinetic energy plus
  // what its viscosity dissipated (computed inside the MPS, from the particle velocity gradients).
  const CouplingStatistics& cs = c.statistics();
  const double onFluid = -a.externalLoads_J, fluidSide = cs.fluidKinetic_J + cs.fluidDissipated_J;
  std::printf(
      "[measured] fluid side: work on the mud %.4f J = fluid kinetic %.4f J + viscous dissipation "
      "%.4f J "
      "(sum %.4f J, %+.1f%%)\n",
      onFluid, cs.fluidKinetic_J, cs.fluidDissipated_J, fluidSide,
      100.0 * (fluidSide - onFluid) / onFluid);
  EXPECT_GT(cs.fluidKinetic_J, 0.0);
  EXPECT_GT(cs.fluidDissipated_J, 0.0);
  // Measured -17.0% at 4 particles across the gap: the MPS projection and shifting dissipate
  // numerically, and the 1.2 mm Stokes layer is two particles thick, so the velocity gradient
  // (and mu gamma_dot^2) is under-resolved. The bound guards that gap, it does not hide it.
  constexpr double kFluidSideTolerance = 0.25;
  EXPECT_LT(std::abs(fluidSide - onFluid), kFluidSideTolerance * onFluid);
}

// The annular return flow drags the string up-hole: each strip's axial viscous traction reaches
// the string's axial DOFs (CouplingOptions::exchangeAxialDrag), the whole string's share being the
// strips' drags times their lengths, and in steady laminar flow that is the concentric annular
// Poiseuille drag on the inner cylinder (Bird, Stewart & Lightfoot sec. 2.4; the pipe stays
// centred here): F/L = 4 mu Q [(b^2-a^2)/ln(b/a) - 2a^2] / [b^4 - a^4 - (b^2-a^2)^2/ln(b/a)].
TEST(CoupledFsi, AnnularReturnFlowDragsTheStringUpHoleAsAnnularPoiseuilleWithin35Percent) {
  Scenario s = ringDownScenario(1200.0, 9.0e-5);  // the study's most viscous mud: steady in ms
  s.fluid->flowRate_L_min = 50.0;
  const DerivedQuantities d = derive(s);
  CouplingOptions co;
  co.couplingStep_s = 5e-4;
  co.tolerance = 1e-2;
  CoupledSolver c(coupledModelFromScenario(s, d), solverOptionsFromScenario(s), co);
  const double a = 0.0355, b = 0.038, gap = b - a, nu = 9.0e-5, mu = nu * 1200.0;
  const double eFold_s = gap * gap / (kPi * kPi * nu);  // slowest viscous mode of the gap
  while (c.structure().time_s() < 6.0 * eFold_s) c.advance(c.couplingStep_s());
  double stripSum = 0.0;
  for (std::size_t k = 0; k < c.strips().size(); ++k)
    stripSum += c.strips()[k].axialDrag_N_m * c.map().stations()[k].length_m();
  const double Q = 50.0 / 60000.0, lnr = std::log(b / a), d2 = b * b - a * a;
  const double steady = -4.0 * mu * Q * (d2 / lnr - 2.0 * a * a) /
                        (b * b * b * b - a * a * a * a - d2 * d2 / lnr) * 1.5;
  const double F = c.fluidAxialForce_N();
  std::printf(
      "[measured] axial drag on the 1.5 m string after %.1f ms: %.4f N (strips %.4f N), annular "
      "Poiseuille %.4f N: "
      "error %+.1f%% at 4 particles across the gap\n",
      1e3 * c.structure().time_s(), F, stripSum, steady, 100.0 * (F - steady) / steady);
  EXPECT_LT(F, 0.0) << "the return flow goes up-hole (-z)";
  EXPECT_NEAR(F, stripSum, 1e-9 * std::abs(stripSum))
      << "the strips' drag, all of it, reaches the nodes";
  // Measured -29.2% at 4 particles across the gap (the wall shear is under-resolved: at 8 across
  // the strip alone is -6.4%, FluidVerification.ConcentricAnnularPoiseuilleInnerWallDrag...).
  constexpr double kTolerance = 0.35;
  EXPECT_LT(std::abs(F - steady), kTolerance * std::abs(steady));
  // Off, the strips still measure it but the string gets none.
  co.exchangeAxialDrag = false;
  CoupledSolver off(coupledModelFromScenario(s, d), solverOptionsFromScenario(s), co);
  for (int k = 0; k < 10; ++k) off.advance(off.couplingStep_s());
  EXPECT_EQ(off.fluidAxialForce_N(), 0.0);
  EXPECT_LT(off.strips()[0].axialDrag_N_m, 0.0);
}
