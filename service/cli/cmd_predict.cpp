// `annulus predict --model MODEL.json [--set KEY=VALUE ...] [--json]`: one prediction with
// uncertainty, natural frequencies and resonance risk. Keys are the operating-point fields
// (rotary_speed_rpm, feed_force_N, flow_rate_L_min, kinematic_viscosity_m2_s, density_kg_m3,
// friction_coefficient, formation_modulus_Pa, pump_pressure_Pa); unset keys take the model's
// base scenario value.
#include <charconv>
#include <cstdio>
#include <iostream>

#include "annulus/advisory/advisor.hpp"
#include "annulus/advisory/prediction_json.hpp"
#include "annulus/core/error.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "cli/command.hpp"

namespace annulus::cli {
namespace {

void print(const char* label, const Estimate& e, const char* unit) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %-22s %12.5g +/- %-10.3g %s\n", label, e.mean, e.std, unit);
  std::cout << buf;
}

int run(const Args& args) {
  const auto advisor = Advisor::fromFile(args.require("model"));
  OperatingPoint point = rom::operatingPointOf(advisor->model().data().baseScenario);
  ProblemList problems;
  for (const std::string& kv : args.values("set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      problems.add("--set " + kv, "expected KEY=VALUE");
      continue;
    }
    const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
    if (rom::operatingPointFieldIndex(key) < 0) {
      problems.add(key, "unknown key; did you mean '" + rom::closestOperatingPointKey(key) + "'?");
      continue;
    }
    double v = 0;
    const auto res = std::from_chars(text.data(), text.data() + text.size(), v);
    if (res.ec != std::errc() || res.ptr != text.data() + text.size()) {
      problems.add(key, "value '" + text + "' is not a number");
      continue;
    }
    rom::setOperatingPointField(point, key, v);
  }
  // Report bad values together with bad keys (one run, every problem).
  try {
    rom::validateOperatingPoint(point);
  } catch (const InputError& e) {
    for (const auto& q : e.problems()) problems.add(q.path, q.message);
  }
  problems.throwIfAny();
  const Prediction p = advisor->predict(point);
  if (args.has("json")) {
    std::cout << predictionToJsonText(p) << "\n";
    return kExitOk;
  }
  std::cout << "model '" << p.modelName << "' " << p.modelVersion << "\n";
  print("friction torque", p.frictionTorque_Nm, "N m");
  print("deviation angle", p.deviationAngle_deg,
        "deg (from downward vertical, + right looking downhole)");
  print("SFED", p.sfed_J_per_m, "J/m");
  print("TREE", p.tree_J, "J");
  print("mean contact force", p.contactForce_N, "N");
  std::cout << "resonance risk: " << toString(p.risk.level) << " (score " << p.risk.score << ")";
  if (p.risk.nearestMode > 0)
    std::cout << ", nearest mode " << p.risk.nearestMode << " at " << p.risk.nearestModeFrequency_Hz
              << " Hz vs " << p.risk.nearestExcitation << " excitation "
              << p.risk.nearestExcitationFrequency_Hz << " Hz, margin " << p.risk.margin * 100
              << "%";
  std::cout << "\nsafe rpm windows:";
  for (const auto& w : p.risk.safeRpmWindows)
    std::cout << " [" << w.from_rpm << ", " << w.to_rpm << "]";
  std::cout << "\nnatural frequencies (Hz):";
  for (const auto& m : p.modes) std::cout << " " << m.frequency_Hz << " (" << m.kind << ")";
  std::cout << "\n";
  if (!p.inEnvelope) {
    std::cout << "OUTSIDE the calibrated envelope (uncertainty widened x" << p.uncertaintyWidening
              << "; a recomputation with the full coupled solver is suggested):\n";
    for (const auto& s : p.outOfEnvelope) std::cout << "  " << s << "\n";
  }
  return kExitOk;
}

const Registrar reg(
    {"predict",
     "annulus predict --model MODEL.json [--set KEY=VALUE ...] [--json]",
     "One prediction from a model artifact: friction torque, deviation angle, SFED, "
     "TREE, contact force with uncertainty, natural frequencies and resonance risk.",
     {"model", "set"},
     {"json"},
     run});

}  // namespace
}  // namespace annulus::cli
