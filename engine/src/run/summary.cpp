#include "run/summary.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "annulus/geometry/derived.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "annulus/scenario/scenario_json.hpp"
#include "annulus/structure/modal.hpp"
#include "annulus/version.hpp"

namespace annulus::run {

using namespace annulus::structure;

namespace {

// The structure's energy audit over the averaging window (end minus start of the cumulative works).
nlohmann::json energyBalanceJson(const EnergyAudit& a, const EnergyAudit& b, bool twoWay) {
  const double drive = b.drive_J - a.drive_J;
  const double works = b.works_J() - a.works_J();
  const double dKin = b.kinetic_J - a.kinetic_J, dStrain = b.strain_J - a.strain_J;
  const double residual = dKin + dStrain - works;
  return {
      {"window_s", b.duration_s - a.duration_s},
      {"drive_work_J", drive},
      {"wall_friction_work_J", b.wallFriction_J - a.wallFriction_J},
      {"wall_normal_work_J", b.wallNormal_J - a.wallNormal_J},
      {"bit_work_J", b.bit_J - a.bit_J},
      {"seal_work_J", b.seal_J - a.seal_J},
      {"damping_work_J", b.damping_J - a.damping_J},
      {"gravity_work_J", b.gravity_J - a.gravity_J},
      {"fluid_work_J", b.externalLoads_J - a.externalLoads_J},
      {"kinetic_energy_change_J", dKin},
      {"strain_energy_change_J", dStrain},
      {"residual_J", residual},
      {"residual_fraction_of_drive_work", drive != 0 ? residual / std::abs(drive) : 0.0},
      {"note",
       twoWay
           ? "works done on the string (negative: dissipated); fluid_work_J is the strips' loads; "
             "residual: the time integration's"
           : "works done on the string (negative: dissipated); residual: the time integration's"}};
}

std::vector<double> lowestFrequencies(const StructureModel& m, const Scenario& s, bool wet) {
  ModalOptions o;
  o.modes = s.modal.modes;
  o.includeAddedMass = wet;
  o.supportStiffness_N_m2 = s.modal.supportStiffness_N_m2;
  o.supportAngle_deg = s.modal.supportAngle_deg;
  std::vector<double> f;
  for (const Mode& md : computeModes(m, o)) f.push_back(md.frequency_Hz);
  return f;
}

nlohmann::json frequenciesJson(const Scenario& s, const DerivedQuantities& d) {
  Scenario dry = s;
  dry.fluid.reset();
  const DerivedQuantities dDry = derive(dry);
  nlohmann::json freq;
  freq["dry"] = lowestFrequencies(structureModelFromScenario(dry, dDry), dry, false);
  freq["wet"] = s.fluid
                    ? nlohmann::json(lowestFrequencies(structureModelFromScenario(s, d), s, true))
                    : nlohmann::json::array();
  return freq;
}

nlohmann::json regimeJson(const SummaryInputs& in) {
  const Scenario& s = in.scenario;
  const DerivedQuantities& d = in.derived;
  const bool twoWay = in.coupled != nullptr;
  if (!d.fluid)
    return {{"fluid", "none"},
            {"approximations", {"dry string; Hertz contact and regularised Coulomb friction"}}};
  const FluidLoading& f = *d.fluid;
  std::vector<std::string> notes;
  if (f.taylorVorticesExpected)
    notes.push_back(
        "Ta > 1700: Taylor vortices expected; a laminar 2-D strip is outside its validity");
  else
    notes.push_back("Ta <= 1700: laminar Couette flow; 2-D strips valid");
  if (twoWay) {
    notes.push_back(
        "2.5-D MPS strips (axial flow as a field); buoyancy analytic in the structure; "
        "strips carry no gravity");
    notes.push_back(
        "fluid pipe centre held >= 2 particle spacings off the wall: the film under a "
        "contact is not resolved (contact is the structure's)");
  } else {
    notes.push_back(
        "fluid as potential-flow added mass (C_m) and buoyancy only: no film forces, no "
        "viscous torque");
  }
  int clamped = 0;
  if (twoWay)
    for (const auto& r : in.coupled->strips()) clamped += r.offsetClamped ? 1 : 0;
  return {{"couette_reynolds", f.couetteReynolds},
          {"taylor_number", f.taylorNumber},
          {"axial_reynolds", f.axialReynolds},
          {"sommerfeld_number", sommerfeldNumber(s, d)},
          {"taylor_vortices_expected", f.taylorVorticesExpected},
          {"strips_with_clamped_offset", clamped},
          {"approximations", notes}};
}

nlohmann::json fluidSideJson(const coupling::CouplingStatistics& cs, const WindowStatistics& w,
                             double fromString) {
  // The fluid's side of the string's work on it (MPS strips, over their tributary lengths).
  const double dKin = cs.fluidKinetic_J - w.startFluidKinetic_J;
  const double dissipated = cs.fluidDissipated_J - w.startFluidDissipated_J;
  const double pump = cs.fluidPumpWork_J - w.startFluidPump_J;
  return {
      {"work_from_string_J", fromString},
      {"pump_work_J", pump},
      {"fluid_kinetic_energy_change_J", dKin},
      {"viscous_dissipation_J", dissipated},
      {"residual_J", fromString + pump - dKin - dissipated},
      {"note",
       "from the particle velocities and their gradients: work from the string + pump work = dKE + "
       "viscous dissipation + residual; the residual is the MPS's own numerical dissipation "
       "(projection, shifting, guards) or gain, and the gradients' error at the strips' "
       "resolution"}};
}

nlohmann::json couplingJson(const SummaryInputs& in) {
  if (!in.coupled)
    return {{"mode", in.scenario.fluid ? "one-way: added mass and buoyancy" : "none"},
            {"iterations", 0},
            {"residuals", nlohmann::json::array()}};
  const coupling::CoupledSolver& c = *in.coupled;
  const coupling::CouplingStatistics& cs = c.statistics();
  nlohmann::json stripInfo = nlohmann::json::array();
  for (const auto& r : c.strips())
    stripInfo.push_back({{"z_m", r.z_m},
                         {"particles", r.particles},
                         {"eccentricity", r.eccentricity},
                         {"offset_clamped", r.offsetClamped}});
  const bool aitken = c.options().accelerator == coupling::CouplingOptions::Accelerator::Aitken;
  const std::string mode = aitken ? "two-way, Aitken-relaxed interface iterations"
                                  : "two-way, interface quasi-Newton (IQN-ILS) iterations";
  const WindowStatistics& w = in.state.window;
  return {
      {"mode", mode},
      {"coupling_step_s", c.couplingStep_s()},
      {"tolerance", c.options().tolerance},
      {"steps", cs.steps},
      {"iterations", cs.iterations},
      {"mean_iterations_per_step", cs.steps ? double(cs.iterations) / cs.steps : 0.0},
      {"max_iterations_in_step", cs.maxIterationsInStep},
      {"max_final_residual", cs.maxFinalResidual},
      {"unconverged_steps", cs.unconvergedSteps},
      {"step_cuts", cs.stepCuts},
      {"min_coupling_step_s", cs.minCouplingStep_s},
      {"fluid_wall_time_s", cs.fluidTime_s},
      {"structure_wall_time_s", cs.structureTime_s},
      {"fluid_steps", cs.fluidSteps},
      {"ppe",
       {{"solves_by_reused_factor", cs.ppeFactorReuses},
        {"mean_cg_iterations_by_reused_factor",
         cs.ppeFactorReuses ? double(cs.ppeFactorReuseIterations) / cs.ppeFactorReuses : 0.0},
        {"other_solves", cs.ppeOtherSolves},
        {"reused_factor_wall_time_s", cs.ppeFactorReuseTime_s},
        {"other_wall_time_s", cs.ppeOtherTime_s}}},
      {"strips", stripInfo},
      {"energy_window_J", {{"wall_friction", w.frictionWork_J}, {"fluid_viscous", w.fluidWork_J}}}};
}

nlohmann::json solverJson(const SummaryInputs& in) {
  const Scenario& s = in.scenario;
  const StructureSolver& solver = in.solver;
  const StepStatistics& st = solver.statistics();
  const bool twoWay = in.coupled != nullptr, wet = s.fluid.has_value();
  const bool explicitPath = s.simulation.integrator == Integrator::ExplicitCentralDifference;
  return {
      {"version", kVersion},
      {"git_commit", gitCommit()},
      {"fluid_model", twoWay ? "two-way MPS strips"
                      : wet  ? "added-mass+buoyancy only"
                             : "none (dry)"},
      {"integrator", toString(s.simulation.integrator)},
      {"linear_solver", toString(s.simulation.linearSolver)},
      {"rho_infinity", s.simulation.rhoInfinity},
      {"time_step_s", explicitPath ? st.minSubstep_s : in.sampleStep_s},
      {"steps", st.steps},
      {"rejected_steps", st.rejectedSteps},
      {"impact_step_reductions", st.impactRejections},
      {"newton_iterations", st.newtonIterations},
      {"max_newton_iterations_per_step", st.maxNewtonIterations},
      {"min_substep_s", st.minSubstep_s},
      {"particles", twoWay ? in.coupled->particles() : 0},
      {"nodes", solver.model().nodes},
      {"mpi_ranks", in.ranks},
      {"wall_time_s", in.wall_s},
      {"static_settle_converged", in.state.settled},
      {"lateral_damping_rate_1_s", solver.model().lateralDampingRate_1_s},
      {"averaging_window_s", {s.simulation.averagingStart_s, s.simulation.endTime_s}},
      {"axis_convention",
       "z downhole from the top drive, y up (gravity -y), x = y cross z (left looking downhole); "
       "spin positive about +z (clockwise looking downhole)"},
      {"deviation_angle_convention",
       "from the downward vertical to the line hole centre -> string centre at "
       "mid-string, positive to the right looking downhole"},
      {"sfed_tree_definition",
       "integrals of T_fric * omega_top and T_drive * omega_top over the averaging window"}};
}

}  // namespace

nlohmann::json buildSummary(const SummaryInputs& in) {
  const WindowStatistics& w = in.state.window;
  const double L = in.solver.model().length_m();
  const bool twoWay = in.coupled != nullptr;
  nlohmann::json summary;
  summary["friction_torque_Nm"] = w.friction.json();
  summary["drive_torque_Nm"] = w.drive.json();
  summary["deviation_angle_deg"] = w.deviation.json();
  summary["contact_force_N"] = w.contact.json();
  summary["lateral_displacement_m"] = w.lateral.json();
  summary["fluid_torque_Nm"] = w.fluid.json();
  // Axial viscous drag of the annular flow on the whole string, along +z (downhole): < 0.
  summary["fluid_axial_force_N"] = w.axial.json();
  summary["sfed_J_per_m"] = w.sfed_J_m;
  summary["tree_J"] = w.tree_J;
  summary["tree_J_per_m"] = w.tree_J / L;
  summary["kinetic_energy_J"] = w.kinetic.json();
  summary["natural_frequencies_Hz"] = frequenciesJson(in.scenario, in.derived);
  if (w.started) {
    summary["energy_balance"] = energyBalanceJson(w.startAudit, in.solver.energyAudit(), twoWay);
    if (twoWay && in.coupled->options().fluidEnergyAudit)
      summary["energy_balance"]["fluid_side"] = fluidSideJson(
          in.coupled->statistics(), w, -summary["energy_balance"]["fluid_work_J"].get<double>());
  }
  summary["regime"] = regimeJson(in);
  summary["coupling"] = couplingJson(in);
  summary["solver"] = solverJson(in);
  summary["scenario"] = nlohmann::json::parse(scenarioToJsonText(in.scenario));
  summary["scenario_hash"] = scenarioHash(in.scenario);
  return summary;
}

}  // namespace annulus::run
