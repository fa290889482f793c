#include "annulus/telemetry/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "annulus/core/error.hpp"
#include "annulus/units/units.hpp"

namespace annulus::telemetry {

namespace {

// Keep equal to models/telemetry/rig-defaults.yaml (tests/unit/telemetry_config_test.cpp).
const char* const kDefaultYaml = R"yaml(
# annulus telemetry conditioning: the compiled-in defaults (engine/src/telemetry/config.cpp holds
# the same text; a test keeps the two equal). Copy this file, change what your rig needs and pass
# it as `annulus replay --map FILE` or StreamConfig.telemetry_yaml. docs/rig-data.md explains
# every key. Keys carry their unit in the name; ranges give theirs beside the numbers.
null_values: [-999.25, -9999]     # also always null: empty samples, NaN, a curve's nullValue
hold_last_good_s: 30              # a rejected or missing value holds the last good one this long
hold_last_good_frames: 30         # the same limit for frames without time (depth logs)
max_issues_per_advisory: 20       # then a count of the rest
aliases:                          # vendor mnemonic -> canonical (WITS record 01 / WITSML)
  GS_TQA: TQA
  GS_RPM: RPMA
  GS_SWOB: WOBA
  GS_HKLD: HKLA
  GS_TFLO: MFIA
  GS_SPPA: SPPA
  GS_CDIA: MDIA
  GS_BPOS: BPOS
  GS_DBTM: DBTM
  GS_DMEA: DMEA
  GS_ROP: ROPA
ranges:                           # plausible values; below min by <= deadband reads as min
  RPMA: {min: 0, max: 1000, unit: rpm, deadband: 1}
  TQA: {min: 0, max: 150, unit: kN.m, deadband: 0.5}
  WOBA: {min: 0, max: 1000, unit: kN, deadband: 5}
  HKLA: {min: 0, max: 10000, unit: kN, deadband: 5}
  MFIA: {min: 0, max: 10000, unit: L/min, deadband: 20}
  SPPA: {min: 0, max: 70000, unit: kPa, deadband: 200}
  MDIA: {min: 500, max: 2700, unit: kg/m3}
  PV: {min: 0.5, max: 500, unit: cP}
  YP: {min: 0, max: 100, unit: Pa}
  DBTM: {min: 0, max: 15000, unit: m}
  DMEA: {min: 0, max: 15000, unit: m}
  BPOS: {min: -5, max: 60, unit: m}
  ROPA: {min: 0, max: 500, unit: m/h}
rig_state:
  on_bottom_tolerance_m: 0.3      # hole depth - bit depth within this, and WOB above the next
  on_bottom_wob_N: 5000
  rotating_rpm: 5
  circulating_flow_L_min: 20
  tripping_speed_m_s: 0.05        # bit speed along the hole (from DBTM, else block position)
  in_slips_hookload_N: 150000     # the block weight plus a margin
friction:                         # back-calculation only on steady windows while rotating
  window_frames: 10
  max_rpm_variation: 0.05         # (max - min) / mean over the window
  max_torque_variation: 0.10
)yaml";

double number(const YAML::Node& n, const std::string& path, double lo, double hi,
              ProblemList& problems) {
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    problems.add(path, "'" + (n.IsScalar() ? n.Scalar() : std::string("<not a scalar>")) +
                           "' is not a number");
    return 0.0;
  }
  problems.requireRange(path, v, lo, hi, "");
  return v;
}

void requireMap(const YAML::Node& n, const std::string& path, const std::set<std::string>& keys,
                ProblemList& problems) {
  if (!n.IsMap()) {
    problems.add(path, "must be a mapping");
    return;
  }
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!keys.empty() && !keys.count(k)) {
      std::string allowed;
      for (const auto& a : keys) allowed += (allowed.empty() ? "" : ", ") + a;
      problems.add(path + "." + k, "unknown key; allowed: " + allowed);
    }
  }
}

std::string knownMnemonics() {
  std::string s;
  for (const auto& c : units::channels()) s += (s.empty() ? "" : ", ") + std::string(c.mnemonic);
  return s;
}

void readAliases(const YAML::Node& n, ConditioningConfig& c, ProblemList& problems) {
  requireMap(n, "aliases", {}, problems);
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string from = kv.first.as<std::string>();
    const std::string to = kv.second.IsScalar() ? kv.second.as<std::string>() : "";
    if (!units::findChannel(to)) {
      problems.add("aliases." + from,
                   "'" + to + "' is not a known mnemonic; known: " + knownMnemonics());
      continue;
    }
    c.aliases[from] = to;
  }
}

void readRanges(const YAML::Node& n, ConditioningConfig& c, ProblemList& problems) {
  requireMap(n, "ranges", {}, problems);
  if (!n.IsMap()) return;
  for (const auto& kv : n) {
    const std::string m = kv.first.as<std::string>();
    const std::string path = "ranges." + m;
    if (!units::findChannel(m)) {
      problems.add(path, "'" + m + "' is not a known mnemonic; known: " + knownMnemonics());
      continue;
    }
    requireMap(kv.second, path, {"min", "max", "unit", "deadband"}, problems);
    if (!kv.second.IsMap()) continue;
    if (!kv.second["min"] || !kv.second["max"] || !kv.second["unit"]) {
      problems.add(path, "needs min, max and unit");
      continue;
    }
    const std::string unit = kv.second["unit"].as<std::string>();
    const double lo = number(kv.second["min"], path + ".min", -1e12, 1e12, problems);
    const double hi = number(kv.second["max"], path + ".max", -1e12, 1e12, problems);
    const double db = kv.second["deadband"]
                          ? number(kv.second["deadband"], path + ".deadband", 0, 1e12, problems)
                          : 0.0;
    try {
      PlausibleRange r{
          units::channelToSI(m, lo, unit, path), units::channelToSI(m, hi, unit, path),
          units::channelToSI(m, db, unit, path) - units::channelToSI(m, 0, unit, path)};
      if (!(r.lo_SI <= r.hi_SI)) {
        problems.add(path, "min " + formatNumber(lo) + " is above max " + formatNumber(hi));
        continue;
      }
      c.ranges[m] = r;
    } catch (const InputError& e) {
      for (const auto& p : e.problems()) problems.add(p.path, p.message);
    }
  }
}

void readRigState(const YAML::Node& n, RigStateThresholds& t, ProblemList& problems) {
  requireMap(n, "rig_state",
             {"on_bottom_tolerance_m", "on_bottom_wob_N", "rotating_rpm", "circulating_flow_L_min",
              "tripping_speed_m_s", "in_slips_hookload_N"},
             problems);
  auto get = [&](const char* key, double& out, double lo, double hi) {
    if (n[key]) out = number(n[key], std::string("rig_state.") + key, lo, hi, problems);
  };
  get("on_bottom_tolerance_m", t.onBottomTolerance_m, 0, 100);
  get("on_bottom_wob_N", t.onBottomWob_N, 0, 1e7);
  get("rotating_rpm", t.rotating_rpm, 0, 1000);
  get("circulating_flow_L_min", t.circulatingFlow_L_min, 0, 1e5);
  get("tripping_speed_m_s", t.trippingSpeed_m_s, 0, 10);
  get("in_slips_hookload_N", t.inSlipsHookload_N, 0, 1e8);
}

void readFriction(const YAML::Node& n, FrictionWindowConfig& f, ProblemList& problems) {
  requireMap(n, "friction", {"window_frames", "max_rpm_variation", "max_torque_variation"},
             problems);
  if (n["window_frames"])
    f.frames =
        static_cast<int>(number(n["window_frames"], "friction.window_frames", 1, 10000, problems));
  if (n["max_rpm_variation"])
    f.maxRpmVariation =
        number(n["max_rpm_variation"], "friction.max_rpm_variation", 0, 10, problems);
  if (n["max_torque_variation"])
    f.maxTorqueVariation =
        number(n["max_torque_variation"], "friction.max_torque_variation", 0, 10, problems);
}

void apply(const YAML::Node& root, TelemetryConfig& c, ProblemList& problems) {
  requireMap(root, "<root>",
             {"null_values", "hold_last_good_s", "hold_last_good_frames", "max_issues_per_advisory",
              "aliases", "ranges", "rig_state", "friction"},
             problems);
  if (!root.IsMap()) return;
  if (const auto n = root["null_values"]) {
    if (!n.IsSequence()) {
      problems.add("null_values", "must be a list of numbers");
    } else {
      c.conditioning.nullValues.clear();
      for (std::size_t i = 0; i < n.size(); ++i)
        c.conditioning.nullValues.push_back(
            number(n[i], "null_values[" + std::to_string(i) + "]", -1e300, 1e300, problems));
    }
  }
  if (root["hold_last_good_s"])
    c.conditioning.holdLastGood_s =
        number(root["hold_last_good_s"], "hold_last_good_s", 0, 86400, problems);
  if (root["hold_last_good_frames"])
    c.conditioning.holdLastGoodFrames = static_cast<int>(
        number(root["hold_last_good_frames"], "hold_last_good_frames", 0, 1e6, problems));
  if (root["max_issues_per_advisory"])
    c.maxIssuesPerAdvisory = static_cast<std::size_t>(
        number(root["max_issues_per_advisory"], "max_issues_per_advisory", 0, 1000, problems));
  if (root["aliases"]) readAliases(root["aliases"], c.conditioning, problems);
  if (root["ranges"]) readRanges(root["ranges"], c.conditioning, problems);
  if (root["rig_state"]) readRigState(root["rig_state"], c.rigState, problems);
  if (root["friction"]) readFriction(root["friction"], c.friction, problems);
}

TelemetryConfig parse(const std::string& yaml, const std::string& source, TelemetryConfig base) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(source, std::string("not valid YAML: ") + e.what());
  }
  if (root.IsNull()) return base;
  ProblemList problems;
  try {
    apply(root, base, problems);
  } catch (const YAML::Exception& e) {
    problems.add(source, std::string("malformed: ") + e.what());
  }
  if (!problems.empty()) {
    std::vector<InputProblem> named;
    for (const auto& p : problems.problems()) named.push_back({source + ": " + p.path, p.message});
    throw InputError(named);
  }
  return base;
}

}  // namespace

const std::string& defaultTelemetryYaml() {
  static const std::string s = std::string(kDefaultYaml).substr(1);  // without the first newline
  return s;
}

const TelemetryConfig& defaultTelemetryConfig() {
  static const TelemetryConfig c = parse(defaultTelemetryYaml(), "<defaults>", TelemetryConfig{});
  return c;
}

TelemetryConfig telemetryConfigFromText(const std::string& yaml, const std::string& source) {
  return parse(yaml, source, defaultTelemetryConfig());
}

TelemetryConfig loadTelemetryConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the telemetry map file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return telemetryConfigFromText(ss.str(), path);
}

}  // namespace annulus::telemetry
