#pragma once
// Subcommands of the `annulus` binary register themselves here, one file each.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "annulus/coupling/simulation.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus::cli {

// Parsed command line of one subcommand: positionals, --flag[=value] / --flag value options
// and repeated --set KEY=VALUE pairs. Unknown flags are rejected by `checkKnown`.
class Args {
 public:
  Args(std::vector<std::string> argv, std::vector<std::string> valueFlags,
       std::vector<std::string> boolFlags);
  const std::vector<std::string>& positionals() const { return positionals_; }
  bool has(const std::string& flag) const;
  std::optional<std::string> value(const std::string& flag) const;
  std::vector<std::string> values(const std::string& flag) const;        // every occurrence
  std::string require(const std::string& flag) const;                    // or InputError
  std::string positional(std::size_t i, const std::string& name) const;  // or InputError
  // --flag as a number within [lo, hi]; nothing when absent; else InputError naming the flag,
  // its value and the range (or that it is not a number).
  std::optional<double> number(const std::string& flag, double lo, double hi) const;
  const std::vector<std::string>& original() const { return original_; }  // as given

 private:
  std::vector<std::string> original_;
  std::vector<std::string> positionals_;
  std::multimap<std::string, std::string> flags_;
};

struct Command {
  std::string name;
  std::string usage;                    // one line: "annulus validate SCENARIO.yaml [--json]"
  std::string summary;                  // what it does, for --help
  std::vector<std::string> valueFlags;  // flags that take a value (without "--")
  std::vector<std::string> boolFlags;   // flags without a value
  std::function<int(const Args&)> run;  // returns the exit code
};

std::map<std::string, Command>& registry();

struct Registrar {
  explicit Registrar(Command c);
};

// --set KEY=VALUE (operating-point keys: rotary_speed_rpm, feed_force_N, flow_rate_L_min,
// kinematic_viscosity_m2_s, density_kg_m3, friction_coefficient, formation_modulus_Pa,
// pump_pressure_Pa) and --dry (no fluid block) applied to a loaded scenario, re-validated.
Scenario applyScenarioOverrides(Scenario s, const Args& args, const std::string& source);

// The run flags that several commands take (InputError naming the flag, its value and the
// choices; the names are annulus/coupling/fidelity.hpp's): --fidelity
// as_given|calibration|standard|fine (as_given when absent), --fluid-model two-way|added-mass
// (two-way when absent), --jobs N (an integer in [1, 1024], 1 when absent).
Fidelity fidelityFlag(const Args& args);
FluidCoupling fluidModelFlag(const Args& args);
int parseJobs(const Args& args);

// Exit codes (docs/interfaces.md): 0 ok, 2 bad input, 1 anything else.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

}  // namespace annulus::cli
