#pragma once
// The resolved scenario as JSON text (echoed in summary.json, hashed for provenance), in the
// same key names as the YAML file.
#include <string>

#include "annulus/scenario/scenario.hpp"

namespace annulus {

std::string scenarioToJsonText(const Scenario& s, bool includeDefaults = true, int indent = -1);

}  // namespace annulus
