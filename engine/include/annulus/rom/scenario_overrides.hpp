#pragma once
// Operating-point overrides of a loaded scenario (`--set KEY=VALUE`, `--dry` on simulate and
// modal, each point of a sweep): sweeps without editing files, validated like the file itself.
#include <string>
#include <vector>

#include "annulus/scenario/scenario.hpp"

namespace annulus::rom {

// `sets` are KEY=VALUE with the operating-point keys (rotary_speed_rpm, feed_force_N,
// flow_rate_L_min, kinematic_viscosity_m2_s, density_kg_m3, friction_coefficient,
// formation_modulus_Pa, pump_pressure_Pa); `dry` drops the fluid block. The result goes through
// the loader again (every range and cross-field check applies); InputError paths are
// "--set KEY" for a bad override and the scenario's key path for a value out of its range.
Scenario applyScenarioOverrides(Scenario s, const std::vector<std::string>& sets, bool dry,
                                const std::string& source);

}  // namespace annulus::rom
