// --set KEY=VALUE and --dry on `simulate` and `modal` (annulus/rom/scenario_overrides.hpp), and
// the run flags (--fidelity, --fluid-model) that decide what a run of it costs.
#include "annulus/rom/scenario_overrides.hpp"

#include <string>
#include <utility>

#include "cli/command.hpp"

namespace annulus::cli {

Scenario applyScenarioOverrides(Scenario s, const Args& args, const std::string& source) {
  return rom::applyScenarioOverrides(std::move(s), args.values("set"), args.has("dry"), source);
}

Fidelity fidelityFlag(const Args& args) {
  return parseFidelity(args.value("fidelity").value_or("as_given"), "--fidelity");
}

FluidCoupling fluidModelFlag(const Args& args) {
  return parseFluidModel(args.value("fluid-model").value_or("two-way"), "--fluid-model");
}

}  // namespace annulus::cli
