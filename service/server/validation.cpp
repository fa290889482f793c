#include "server/validation.hpp"

#include <cmath>

#include "annulus/rom/operating_point.hpp"

namespace annulus::server {

void checkOperatingPoint(const OperatingPoint& p, const std::string& prefix,
                         ProblemList& problems) {
  // The engine's one table of admissible ranges (annulus/rom/operating_point.hpp).
  rom::checkOperatingPoint(p, prefix, problems);
}

OperatingPoint toOperatingPoint(const v1::OperatingPoint& in, const std::string& prefix,
                                ProblemList& problems, bool requireRpm) {
  OperatingPoint p;  // defaults documented in the proto are the engine's defaults
  if (in.has_rotary_speed_rpm()) {
    p.rotarySpeed_rpm = in.rotary_speed_rpm();
  } else if (requireRpm) {
    problems.add(prefix + "rotary_speed_rpm",
                 "is required (" + rom::describeRange(rom::operatingPointFields().front()) + ")");
  }
  if (in.has_feed_force_n()) p.feedForce_N = in.feed_force_n();
  if (in.has_flow_rate_l_min()) p.flowRate_L_min = in.flow_rate_l_min();
  if (in.has_kinematic_viscosity_m2_s()) p.kinematicViscosity_m2_s = in.kinematic_viscosity_m2_s();
  if (in.has_density_kg_m3()) p.density_kg_m3 = in.density_kg_m3();
  if (in.has_friction_coefficient()) p.frictionCoefficient = in.friction_coefficient();
  if (in.has_formation_modulus_pa()) p.formationModulus_Pa = in.formation_modulus_pa();
  if (in.has_pump_pressure_pa()) p.pumpPressure_Pa = in.pump_pressure_pa();
  checkOperatingPoint(p, prefix, problems);
  return p;
}

void toProto(const OperatingPoint& p, v1::OperatingPoint* out) {
  out->set_rotary_speed_rpm(p.rotarySpeed_rpm);
  out->set_feed_force_n(p.feedForce_N);
  out->set_flow_rate_l_min(p.flowRate_L_min);
  out->set_kinematic_viscosity_m2_s(p.kinematicViscosity_m2_s);
  out->set_density_kg_m3(p.density_kg_m3);
  out->set_friction_coefficient(p.frictionCoefficient);
  out->set_formation_modulus_pa(p.formationModulus_Pa);
  out->set_pump_pressure_pa(p.pumpPressure_Pa);
}

namespace {
void toProto(const Estimate& e, v1::Estimate* out) {
  out->set_mean(e.mean);
  out->set_std(e.std);
}
v1::RiskLevel toProto(RiskLevel level) {
  switch (level) {
    case RiskLevel::Low:
      return v1::RISK_LEVEL_LOW;
    case RiskLevel::Moderate:
      return v1::RISK_LEVEL_MODERATE;
    case RiskLevel::High:
      return v1::RISK_LEVEL_HIGH;
  }
  return v1::RISK_LEVEL_UNSPECIFIED;
}
}  // namespace

void toProto(const Prediction& p, v1::Prediction* out) {
  toProto(p.frictionTorque_Nm, out->mutable_friction_torque_nm());
  toProto(p.deviationAngle_deg, out->mutable_deviation_angle_deg());
  toProto(p.sfed_J_per_m, out->mutable_sfed_j_per_m());
  toProto(p.tree_J, out->mutable_tree_j());
  toProto(p.contactForce_N, out->mutable_contact_force_n());
  for (const NaturalMode& m : p.modes) {
    v1::NaturalMode* pm = out->add_modes();
    pm->set_frequency_hz(m.frequency_Hz);
    pm->set_kind(m.kind);
  }
  v1::ResonanceRisk* r = out->mutable_resonance();
  r->set_score(p.risk.score);
  r->set_level(toProto(p.risk.level));
  r->set_nearest_mode(p.risk.nearestMode);
  r->set_nearest_mode_frequency_hz(p.risk.nearestModeFrequency_Hz);
  r->set_nearest_excitation(p.risk.nearestExcitation);
  r->set_nearest_excitation_frequency_hz(p.risk.nearestExcitationFrequency_Hz);
  r->set_margin(p.risk.margin);
  for (const RpmWindow& w : p.risk.safeRpmWindows) {
    v1::RpmWindow* pw = r->add_safe_rpm_windows();
    pw->set_from_rpm(w.from_rpm);
    pw->set_to_rpm(w.to_rpm);
  }
  out->set_in_envelope(p.inEnvelope);
  for (const std::string& s : p.outOfEnvelope) out->add_out_of_envelope(s);
  out->set_model_name(p.modelName);
  out->set_model_version(p.modelVersion);
  out->set_uncertainty_widening(p.uncertaintyWidening);
  out->set_recomputation_suggested(p.recomputationSuggested);
}

void toProto(const ModelInfo& info, v1::ModelInfo* out) {
  out->set_name(info.name);
  out->set_version(info.version);
  out->set_path(info.path);
  out->set_schema_version(info.schemaVersion);
  out->set_created_at(info.createdAt);
  out->set_solver_version(info.solverVersion);
  out->set_training_runs(info.trainingRuns);
  for (const auto& [input, range] : info.envelope) {
    v1::EnvelopeRange* e = out->add_envelope();
    e->set_input(input);
    e->set_lo(range.first);
    e->set_hi(range.second);
  }
}

grpc::Status invalidArgument(const InputError& error) {
  return statusWithViolations(grpc::StatusCode::INVALID_ARGUMENT, "", error.problems());
}

}  // namespace annulus::server
