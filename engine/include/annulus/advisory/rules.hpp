#pragma once
// The study's field strategies as a data-driven rule set (models/advisory/field-strategies.yaml).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "annulus/advisory/types.hpp"

namespace annulus::advisory {

enum class Severity { Info, Advise, Warning };
const char* toString(Severity s);

struct Condition {
  enum class Op { Less, LessEqual, Greater, GreaterEqual, Inside, Outside };
  std::string var;
  Op op = Op::Less;
  double value = 0.0;         // for < <= > >=
  double lo = 0.0, hi = 0.0;  // for inside / outside
  bool holds(double x) const;
  std::string describe() const;  // "friction_coefficient > 0.15"
};

struct Rule {
  std::string id;
  std::string title;
  Severity severity = Severity::Advise;
  std::vector<Condition> when;
  std::map<std::string, std::pair<double, double>> targets;  // setpoint windows
  std::string action;
  std::string rationale;
  std::string source;
};

// What a rule is evaluated on. Variables absent here (e.g. a trend outside a stream) make any
// condition on them false, so the rule does not fire.
struct RuleContext {
  OperatingPoint point;
  std::optional<Prediction> prediction;
  std::optional<double> pumpPressureRate_Pa_s;
  std::optional<double> variable(const std::string& name) const;
};

struct FiredRule {
  const Rule* rule = nullptr;
  std::vector<std::string> matched;  // each condition with the value it saw
};

class RuleSet {
 public:
  // Throws InputError naming "rules[i].field" for any problem (unknown variable, bad op, ...).
  static RuleSet fromFile(const std::string& path);
  static RuleSet fromText(const std::string& yaml, const std::string& source = "<text>");
  static const std::vector<std::string>& knownVariables();

  const std::vector<Rule>& rules() const { return rules_; }
  std::vector<FiredRule> evaluate(const RuleContext& ctx) const;  // in file order

 private:
  std::vector<Rule> rules_;
};

}  // namespace annulus::advisory
