#include "annulus/rom/scenario_overrides.hpp"

#include <algorithm>
#include <stdexcept>

#include "annulus/core/error.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/scenario/scenario_json.hpp"

namespace annulus::rom {

Scenario applyScenarioOverrides(Scenario s, const std::vector<std::string>& sets, bool dry,
                                const std::string& source) {
  if (sets.empty() && !dry) return s;
  // The scenario paths the overrides replace: a default the file left there is no longer one.
  std::vector<std::string> replaced;
  if (dry) {
    s.fluid.reset();
    replaced.push_back("fluid.");
  }
  for (const std::string& kv : sets) {
    const auto eq = kv.find('=');
    const std::string key = kv.substr(0, eq);
    if (eq == std::string::npos) throw InputError("--set " + kv, "expected KEY=VALUE");
    const std::string text = kv.substr(eq + 1);
    double v = 0.0;
    try {
      std::size_t used = 0;
      v = std::stod(text, &used);
      if (used != text.size()) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw InputError("--set " + key, "'" + text + "' is not a number (SI, in the key's unit)");
    }
    const bool fluidKey =
        key == "flow_rate_L_min" || key == "density_kg_m3" || key == "kinematic_viscosity_m2_s";
    if (fluidKey && !s.fluid)
      throw InputError("--set " + key, "the scenario has no fluid block (dry run)");
    replaced.push_back(key == "rotary_speed_rpm"           ? "operation.rotary_speed_rpm"
                       : key == "feed_force_N"             ? "operation.feed_force_N"
                       : key == "pump_pressure_Pa"         ? "operation.pump_pressure_Pa"
                       : key == "friction_coefficient"     ? "contact.friction_coefficient"
                       : key == "formation_modulus_Pa"     ? "well.formation.youngs_modulus_Pa"
                       : key == "kinematic_viscosity_m2_s" ? "fluid.rheology."
                                                           : "fluid." + key);
    if (key == "rotary_speed_rpm")
      s.operation.rotarySpeed_rpm = v;
    else if (key == "feed_force_N")
      s.operation.feedForce_N = v;
    else if (key == "pump_pressure_Pa")
      s.operation.pumpPressure_Pa = v;
    else if (key == "friction_coefficient")
      s.contact.frictionCoefficient = v;
    else if (key == "formation_modulus_Pa")
      s.well.formation.youngsModulus_Pa = v;
    else if (key == "flow_rate_L_min")
      s.fluid->flowRate_L_min = v;
    else if (key == "density_kg_m3")
      s.fluid->density_kg_m3 = v;
    else if (key == "kinematic_viscosity_m2_s") {
      s.fluid->rheology = RheologySpec{};
      s.fluid->rheology.model = RheologyModel::Newtonian;
      s.fluid->rheology.kinematicViscosity_m2_s = v;
    } else {
      throw InputError("--set " + key, "unknown key; did you mean '" +
                                           rom::closestOperatingPointKey(key) +
                                           "'? (operating-point keys of the scenario)");
    }
  }
  // Through the loader again: every range and cross-field check applies to the result. The text
  // it reads spells out every field, so the file's defaults are carried over by hand (the run's
  // record, summary.json's scenario.applied_defaults, would otherwise lose them).
  Scenario out = loadScenarioText(scenarioToJsonText(s, false), source + " with --set/--dry");
  std::vector<std::string> defaults;
  for (const std::string& d : s.appliedDefaults) {
    bool gone = false;
    for (const std::string& r : replaced) gone = gone || d.rfind(r, 0) == 0;
    if (!gone) defaults.push_back(d);
  }
  for (const std::string& d : out.appliedDefaults)
    if (std::find(defaults.begin(), defaults.end(), d) == defaults.end()) defaults.push_back(d);
  out.appliedDefaults = std::move(defaults);
  return out;
}

}  // namespace annulus::rom
