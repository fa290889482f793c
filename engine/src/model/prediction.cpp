#include "annulus/model/prediction.hpp"

#include <cmath>
#include <utility>

namespace annulus {

const char* toString(RiskLevel level) {
  switch (level) {
    case RiskLevel::Low:
      return "LOW";
    case RiskLevel::Moderate:
      return "MODERATE";
    case RiskLevel::High:
      return "HIGH";
  }
  return "?";
}

std::string firstNonFiniteField(const Prediction& p) {
  const std::pair<const char*, const Estimate*> estimates[] = {
      {"friction_torque_Nm", &p.frictionTorque_Nm},
      {"deviation_angle_deg", &p.deviationAngle_deg},
      {"sfed_J_per_m", &p.sfed_J_per_m},
      {"tree_J", &p.tree_J},
      {"contact_force_N", &p.contactForce_N}};
  for (const auto& [name, e] : estimates)
    if (!std::isfinite(e->mean) || !std::isfinite(e->std)) return name;
  if (!std::isfinite(p.uncertaintyWidening)) return "uncertainty_widening";
  for (std::size_t i = 0; i < p.modes.size(); ++i)
    if (!std::isfinite(p.modes[i].frequency_Hz)) return "modes[" + std::to_string(i) + "]";
  const ResonanceRisk& r = p.risk;
  if (!std::isfinite(r.score) || !std::isfinite(r.margin) ||
      !std::isfinite(r.nearestModeFrequency_Hz) || !std::isfinite(r.nearestExcitationFrequency_Hz))
    return "resonance";
  for (const RpmWindow& w : r.safeRpmWindows)
    if (!std::isfinite(w.from_rpm) || !std::isfinite(w.to_rpm)) return "resonance.safe_rpm_windows";
  return {};
}

}  // namespace annulus
