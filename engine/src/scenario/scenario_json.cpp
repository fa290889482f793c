#include "annulus/scenario/scenario_json.hpp"

#include <nlohmann/json.hpp>

namespace annulus {

std::string scenarioToJsonText(const Scenario& s, bool includeDefaults, int indent) {
  using nlohmann::json;
  json j;
  j["name"] = s.name;
  j["well"] = {{"hole_diameter_m", s.well.holeDiameter_m},
               {"inclination_deg", s.well.inclination_deg},
               {"formation",
                {{"youngs_modulus_Pa", s.well.formation.youngsModulus_Pa},
                 {"poisson_ratio", s.well.formation.poissonRatio},
                 {"density_kg_m3", s.well.formation.density_kg_m3}}}};
  j["string"] = {{"length_m", s.string.length_m},
                 {"outer_diameter_m", s.string.outerDiameter_m},
                 {"inner_diameter_m", s.string.innerDiameter_m},
                 {"material",
                  {{"youngs_modulus_Pa", s.string.material.youngsModulus_Pa},
                   {"poisson_ratio", s.string.material.poissonRatio},
                   {"density_kg_m3", s.string.material.density_kg_m3}}},
                 {"elements", s.string.elements}};
  if (s.fluid) {
    const FluidSpec& f = *s.fluid;
    json rh = {{"model", toString(f.rheology.model)}};
    switch (f.rheology.model) {
      case RheologyModel::Newtonian:
        rh["kinematic_viscosity_m2_s"] = f.rheology.kinematicViscosity_m2_s;
        break;
      case RheologyModel::PowerLaw:
        rh["consistency_index_Pa_sn"] = f.rheology.consistencyIndex_Pa_sn;
        rh["flow_behaviour_index"] = f.rheology.flowBehaviourIndex;
        break;
      case RheologyModel::Bingham:
        rh["plastic_viscosity_Pa_s"] = f.rheology.plasticViscosity_Pa_s;
        rh["yield_stress_Pa"] = f.rheology.yieldStress_Pa;
        break;
      case RheologyModel::HerschelBulkley:
        rh["consistency_index_Pa_sn"] = f.rheology.consistencyIndex_Pa_sn;
        rh["flow_behaviour_index"] = f.rheology.flowBehaviourIndex;
        rh["yield_stress_Pa"] = f.rheology.yieldStress_Pa;
        break;
    }
    j["fluid"] = {{"density_kg_m3", f.density_kg_m3},
                  {"rheology", rh},
                  {"flow_rate_L_min", f.flowRate_L_min},
                  {"particle_spacing_m", f.particleSpacing_m},
                  {"strips", f.strips}};
  }
  j["operation"] = {{"rotary_speed_rpm", s.operation.rotarySpeed_rpm},
                    {"feed_force_N", s.operation.feedForce_N},
                    {"pump_pressure_Pa", s.operation.pumpPressure_Pa},
                    {"seal_torque_Nm", s.operation.sealTorque_Nm},
                    {"ramp_time_s", s.operation.rampTime_s}};
  j["contact"] = {{"friction_coefficient", s.contact.frictionCoefficient},
                  {"bit_friction_coefficient", s.contact.bitFrictionCoefficient},
                  {"damping_coefficient_N_s_m3", s.contact.dampingCoefficient_Ns_m3},
                  {"damping_exponent_velocity", s.contact.dampingExponentVelocity},
                  {"damping_exponent_indentation", s.contact.dampingExponentIndentation},
                  {"slip_regularisation_m_s", s.contact.slipRegularisation_m_s}};
  j["boundary"] = {{"top_lateral", toString(s.boundary.topLateral)},
                   {"bit_lateral", toString(s.boundary.bitLateral)}};
  j["simulation"] = {{"end_time_s", s.simulation.endTime_s},
                     {"output_interval_s", s.simulation.outputInterval_s},
                     {"time_step_s", s.simulation.timeStep_s},
                     {"averaging_start_s", s.simulation.averagingStart_s},
                     {"integrator", toString(s.simulation.integrator)},
                     {"linear_solver", toString(s.simulation.linearSolver)},
                     {"rho_infinity", s.simulation.rhoInfinity},
                     {"seed", s.simulation.seed}};
  j["modal"] = {{"modes", s.modal.modes},
                {"support_angle_deg", s.modal.supportAngle_deg},
                {"support_stiffness_N_m2", s.modal.supportStiffness_N_m2}};
  if (includeDefaults) j["applied_defaults"] = s.appliedDefaults;
  return j.dump(indent);
}

}  // namespace annulus
