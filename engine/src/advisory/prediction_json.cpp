#include "annulus/advisory/prediction_json.hpp"

#include <nlohmann/json.hpp>

namespace annulus {

std::string predictionToJsonText(const Prediction& p, int indent) {
  using nlohmann::json;
  auto est = [](const Estimate& e) { return json{{"mean", e.mean}, {"std", e.std}}; };
  json modes = json::array();
  for (const auto& m : p.modes)
    modes.push_back({{"frequency_Hz", m.frequency_Hz}, {"kind", m.kind}});
  json windows = json::array();
  for (const auto& w : p.risk.safeRpmWindows)
    windows.push_back({{"from_rpm", w.from_rpm}, {"to_rpm", w.to_rpm}});
  json j = {{"model", {{"name", p.modelName}, {"version", p.modelVersion}}},
            {"friction_torque_Nm", est(p.frictionTorque_Nm)},
            {"deviation_angle_deg", est(p.deviationAngle_deg)},
            {"sfed_J_per_m", est(p.sfed_J_per_m)},
            {"tree_J", est(p.tree_J)},
            {"contact_force_N", est(p.contactForce_N)},
            {"natural_modes", modes},
            {"resonance_risk",
             {{"score", p.risk.score},
              {"level", toString(p.risk.level)},
              {"nearest_mode", p.risk.nearestMode},
              {"nearest_mode_frequency_Hz", p.risk.nearestModeFrequency_Hz},
              {"nearest_excitation", p.risk.nearestExcitation},
              {"nearest_excitation_frequency_Hz", p.risk.nearestExcitationFrequency_Hz},
              {"margin", p.risk.margin},
              {"safe_rpm_windows", windows}}},
            {"in_envelope", p.inEnvelope},
            {"out_of_envelope", p.outOfEnvelope},
            {"uncertainty_widening", p.uncertaintyWidening},
            {"recomputation_suggested", p.recomputationSuggested},
            {"deviation_angle_convention",
             "from the downward vertical, positive to the right looking downhole"}};
  return j.dump(indent);
}

}  // namespace annulus
