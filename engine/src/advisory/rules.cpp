#include "annulus/advisory/rules.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "annulus/core/error.hpp"

namespace annulus::advisory {

const char* toString(Severity s) {
  switch (s) {
    case Severity::Info:
      return "info";
    case Severity::Advise:
      return "advise";
    case Severity::Warning:
      return "warning";
  }
  return "?";
}

bool Condition::holds(double x) const {
  if (!std::isfinite(x)) return false;
  switch (op) {
    case Op::Less:
      return x < value;
    case Op::LessEqual:
      return x <= value;
    case Op::Greater:
      return x > value;
    case Op::GreaterEqual:
      return x >= value;
    case Op::Inside:
      return x >= lo && x <= hi;
    case Op::Outside:
      return x < lo || x > hi;
  }
  return false;
}

std::string Condition::describe() const {
  switch (op) {
    case Op::Less:
      return var + " < " + formatNumber(value);
    case Op::LessEqual:
      return var + " <= " + formatNumber(value);
    case Op::Greater:
      return var + " > " + formatNumber(value);
    case Op::GreaterEqual:
      return var + " >= " + formatNumber(value);
    case Op::Inside:
      return var + " inside [" + formatNumber(lo) + ", " + formatNumber(hi) + "]";
    case Op::Outside:
      return var + " outside [" + formatNumber(lo) + ", " + formatNumber(hi) + "]";
  }
  return var;
}

const std::vector<std::string>& RuleSet::knownVariables() {
  static const std::vector<std::string> v = {
      "rotary_speed_rpm",         "feed_force_N",        "flow_rate_L_min",
      "kinematic_viscosity_m2_s", "density_kg_m3",       "friction_coefficient",
      "formation_modulus_Pa",     "pump_pressure_Pa",    "pump_pressure_rate_Pa_s",
      "friction_torque_Nm",       "deviation_angle_deg", "resonance_score"};
  return v;
}

std::optional<double> RuleContext::variable(const std::string& n) const {
  const OperatingPoint& p = point;
  if (n == "rotary_speed_rpm") return p.rotarySpeed_rpm;
  if (n == "feed_force_N") return p.feedForce_N;
  if (n == "flow_rate_L_min") return p.flowRate_L_min;
  if (n == "kinematic_viscosity_m2_s") return p.kinematicViscosity_m2_s;
  if (n == "density_kg_m3") return p.density_kg_m3;
  if (n == "friction_coefficient") return p.frictionCoefficient;
  if (n == "formation_modulus_Pa") return p.formationModulus_Pa;
  if (n == "pump_pressure_Pa") return p.pumpPressure_Pa;
  if (n == "pump_pressure_rate_Pa_s") return pumpPressureRate_Pa_s;
  if (prediction) {
    if (n == "friction_torque_Nm") return prediction->frictionTorque_Nm.mean;
    if (n == "deviation_angle_deg") return prediction->deviationAngle_deg.mean;
    if (n == "resonance_score") return prediction->risk.score;
  }
  return std::nullopt;
}

namespace {

double number(const YAML::Node& n, const std::string& path, ProblemList& problems) {
  if (!n || !n.IsScalar()) {
    problems.add(path, "expected a number");
    return std::nan("");
  }
  try {
    const double x = n.as<double>();
    problems.requireFinite(path, x);
    return x;
  } catch (const YAML::Exception&) {
    problems.add(path, "expected a number, got '" + n.Scalar() + "'");
    return std::nan("");
  }
}

std::string text(const YAML::Node& n, const std::string& path, ProblemList& problems) {
  if (!n || !n.IsScalar() || n.Scalar().empty()) {
    problems.add(path, "required text is missing");
    return {};
  }
  return n.Scalar();
}

bool isKnownVariable(const std::string& v) {
  const auto& k = RuleSet::knownVariables();
  return std::find(k.begin(), k.end(), v) != k.end();
}

std::string knownList() {
  std::string s;
  for (const auto& v : RuleSet::knownVariables()) s += (s.empty() ? "" : ", ") + v;
  return s;
}

Condition parseCondition(const YAML::Node& node, const std::string& cp, ProblemList& problems) {
  Condition c;
  c.var = text(node["var"], cp + ".var", problems);
  if (!c.var.empty() && !isKnownVariable(c.var))
    problems.add(cp + ".var", "unknown variable '" + c.var + "'; known: " + knownList());
  const std::string op = text(node["op"], cp + ".op", problems);
  using Op = Condition::Op;
  if (op == "<")
    c.op = Op::Less;
  else if (op == "<=")
    c.op = Op::LessEqual;
  else if (op == ">")
    c.op = Op::Greater;
  else if (op == ">=")
    c.op = Op::GreaterEqual;
  else if (op == "inside")
    c.op = Op::Inside;
  else if (op == "outside")
    c.op = Op::Outside;
  else if (!op.empty())
    problems.add(cp + ".op", "'" + op + "' is not one of < <= > >= inside outside");
  if (c.op == Op::Inside || c.op == Op::Outside) {
    const YAML::Node range = node["range"];
    if (!range || !range.IsSequence() || range.size() != 2) {
      problems.add(cp + ".range", "expected [lo, hi]");
    } else {
      c.lo = number(range[0], cp + ".range[0]", problems);
      c.hi = number(range[1], cp + ".range[1]", problems);
      if (c.lo > c.hi) problems.add(cp + ".range", "lo must not exceed hi");
    }
  } else {
    c.value = number(node["value"], cp + ".value", problems);
  }
  return c;
}

}  // namespace

RuleSet RuleSet::fromText(const std::string& yaml, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(source, std::string("not valid YAML: ") + e.what());
  }
  ProblemList problems;
  if (!root.IsMap() || !root["schema_version"] || !root["schema_version"].IsScalar() ||
      root["schema_version"].Scalar() != "1")
    throw InputError(source + ".schema_version", "expected schema_version: 1");
  const YAML::Node rules = root["rules"];
  if (!rules || !rules.IsSequence() || rules.size() == 0)
    throw InputError(source + ".rules", "expected a non-empty list of rules");
  RuleSet set;
  for (std::size_t i = 0; i < rules.size(); ++i) {
    const YAML::Node r = rules[i];
    const std::string p = "rules[" + std::to_string(i) + "]";
    if (!r.IsMap()) {
      problems.add(p, "expected a mapping");
      continue;
    }
    Rule rule;
    rule.id = text(r["id"], p + ".id", problems);
    for (const auto& other : set.rules_)
      if (!rule.id.empty() && other.id == rule.id)
        problems.add(p + ".id", "duplicate id '" + rule.id + "'");
    rule.title = text(r["title"], p + ".title", problems);
    rule.action = text(r["action"], p + ".action", problems);
    rule.rationale = text(r["rationale"], p + ".rationale", problems);
    rule.source = text(r["source"], p + ".source", problems);
    const std::string sev = text(r["severity"], p + ".severity", problems);
    if (sev == "info")
      rule.severity = Severity::Info;
    else if (sev == "advise")
      rule.severity = Severity::Advise;
    else if (sev == "warning")
      rule.severity = Severity::Warning;
    else if (!sev.empty())
      problems.add(p + ".severity", "'" + sev + "' is not one of info | advise | warning");
    const YAML::Node when = r["when"];
    if (!when || !when.IsSequence() || when.size() == 0) {
      problems.add(p + ".when", "expected a non-empty list of conditions");
    } else {
      for (std::size_t k = 0; k < when.size(); ++k)
        rule.when.push_back(
            parseCondition(when[k], p + ".when[" + std::to_string(k) + "]", problems));
    }
    if (const YAML::Node t = r["targets"]) {
      if (!t.IsMap()) {
        problems.add(p + ".targets", "expected a mapping variable -> [lo, hi]");
      } else {
        for (auto it = t.begin(); it != t.end(); ++it) {
          const std::string var = it->first.as<std::string>();
          const std::string tp = p + ".targets." + var;
          if (!isKnownVariable(var)) problems.add(tp, "unknown variable; known: " + knownList());
          if (!it->second.IsSequence() || it->second.size() != 2) {
            problems.add(tp, "expected [lo, hi]");
            continue;
          }
          const double lo = number(it->second[0], tp + "[0]", problems);
          const double hi = number(it->second[1], tp + "[1]", problems);
          if (lo > hi) problems.add(tp, "lo must not exceed hi");
          rule.targets[var] = {lo, hi};
        }
      }
    }
    static const std::vector<std::string> keys = {"id",      "title",  "severity",  "when",
                                                  "targets", "action", "rationale", "source"};
    for (auto it = r.begin(); it != r.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (std::find(keys.begin(), keys.end(), k) == keys.end())
        problems.add(p + "." + k, "unknown key");
    }
    set.rules_.push_back(std::move(rule));
  }
  problems.throwIfAny();
  return set;
}

RuleSet RuleSet::fromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open rules file");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromText(ss.str(), path);
}

std::vector<FiredRule> RuleSet::evaluate(const RuleContext& ctx) const {
  std::vector<FiredRule> out;
  for (const Rule& r : rules_) {
    FiredRule f{&r, {}};
    bool all = true;
    for (const Condition& c : r.when) {
      const std::optional<double> x = ctx.variable(c.var);
      if (!x || !c.holds(*x)) {
        all = false;
        break;
      }
      f.matched.push_back(c.describe() + " (is " + formatNumber(*x) + ")");
    }
    if (all) out.push_back(std::move(f));
  }
  return out;
}

}  // namespace annulus::advisory
