// Shared YAML input reader (see yaml_reader.hpp); docs/interfaces.md "Scenario file", "Well file".
#include "core/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <locale>
#include <sstream>

#include "annulus/core/did_you_mean.hpp"

namespace annulus::yamlio {

std::string describeNode(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "null";
}

bool parseDouble(const std::string& s, double& out) {
  // YAML 1.2 core-schema spellings of the non-finite floats parse, so that they are reported as
  // "not a finite number" rather than as a type error.
  if (s == ".nan" || s == ".NaN" || s == ".NAN") return out = std::nan(""), true;
  if (s == ".inf" || s == ".Inf" || s == ".INF" || s == "+.inf" || s == "+.Inf")
    return out = HUGE_VAL, true;
  if (s == "-.inf" || s == "-.Inf" || s == "-.INF") return out = -HUGE_VAL, true;
  std::istringstream is(s);
  is.imbue(std::locale::classic());
  is >> out;
  return !is.fail() && is.eof();
}

std::optional<KeyUnit> keyUnit(const std::string& key) {
  using Q = units::Quantity;
  auto ends = [&](const char* suf) {
    const std::string s(suf);
    return key.size() > s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0;
  };
  if (key.rfind("yield_stress", 0) == 0) return KeyUnit{Q::YieldStress, "Pa"};
  if (ends("_kg_m3")) return KeyUnit{Q::Density, "kg/m3"};
  if (ends("_kg_m")) return KeyUnit{Q::LinearMass, "kg/m"};
  if (ends("_m2_s")) return KeyUnit{Q::KinematicViscosity, "m2/s"};
  if (ends("_Pa_s")) return KeyUnit{Q::DynamicViscosity, "Pa.s"};
  if (ends("_L_min")) return KeyUnit{Q::FlowRate, "L/min"};
  if (ends("_rpm")) return KeyUnit{Q::RotarySpeed, "rpm"};
  if (ends("_Nm")) return KeyUnit{Q::Torque, "N.m"};
  if (ends("_m_s")) return KeyUnit{Q::Velocity, "m/s"};
  if (ends("_Pa")) return KeyUnit{Q::Pressure, "Pa"};
  if (ends("_N")) return KeyUnit{Q::Force, "N"};
  if (ends("_m")) return KeyUnit{Q::Length, "m"};
  if (ends("_deg")) return KeyUnit{Q::PlaneAngle, "deg"};
  return std::nullopt;
}

std::optional<double> scalarInUnit(const YAML::Node& v, const std::string& p,
                                   std::optional<KeyUnit> ku, ProblemList& problems) {
  double x = 0;
  if (!v.IsScalar()) {
    problems.add(p, "expected a number, got " + describeNode(v));
    return std::nullopt;
  }
  const std::string& text = v.Scalar();
  if (parseDouble(text, x)) return x;
  // Field units at the edge: "3 in", "600 psi", "9.5 ppg" convert to the key's own unit.
  const auto sp = text.find_first_of(" \t");
  double number = 0;
  if (sp == std::string::npos || !parseDouble(text.substr(0, sp), number) || !ku) {
    problems.add(p, "expected a number" +
                        std::string(ku ? " (optionally with a unit, e.g. '3 in')" : "") +
                        ", got '" + text + "'");
    return std::nullopt;
  }
  const std::string u = text.substr(text.find_first_not_of(" \t", sp));
  try {
    return units::fromSI(units::toSI(number, u, ku->quantity, p), ku->symbol, ku->quantity, p);
  } catch (const InputError& e) {
    for (const auto& pr : e.problems()) problems.add(pr.path, pr.message);
    return std::nullopt;
  }
}

MapReader::MapReader(YAML::Node node, std::string path, ProblemList& problems,
                     std::vector<std::string>& defaults)
    : node_(std::move(node)), path_(std::move(path)), problems_(problems), defaults_(defaults) {}

std::string MapReader::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

bool MapReader::present(const std::string& key) const {
  return node_.IsMap() && node_[key].IsDefined();
}

double MapReader::number(const std::string& key, double lo, double hi, const std::string& unit,
                         std::optional<double> def, bool loEx, bool hiEx) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key) || node_[key].IsNull()) {
    if (def) {
      defaults_.push_back(p + " = " + formatNumber(*def) + (unit.empty() ? "" : " " + unit));
      return *def;
    }
    problems_.add(p, "required key is missing (allowed " + formatNumber(lo) + " to " +
                         formatNumber(hi) + (unit.empty() ? "" : " " + unit) + ")");
    return std::nan("");
  }
  const std::optional<double> x = scalarInUnit(node_[key], p, keyUnit(key), problems_);
  if (!x) return std::nan("");
  problems_.requireRange(p, *x, lo, hi, unit, loEx, hiEx);
  return *x;
}

int MapReader::integer(const std::string& key, int lo, int hi, std::optional<int> def) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key) || node_[key].IsNull()) {
    if (def) {
      defaults_.push_back(p + " = " + std::to_string(*def));
      return *def;
    }
    problems_.add(p, "required key is missing (allowed integer " + std::to_string(lo) + " to " +
                         std::to_string(hi) + ")");
    return 0;
  }
  const YAML::Node v = node_[key];
  double x = 0;
  if (!v.IsScalar() || !parseDouble(v.Scalar(), x) || x != std::floor(x)) {
    problems_.add(p, "expected an integer, got " + describeNode(v));
    return 0;
  }
  if (x < lo || x > hi) {
    problems_.add(p, "value " + formatNumber(x) + " is out of range; allowed integer [" +
                         std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return 0;
  }
  return static_cast<int>(x);
}

int MapReader::choice(const std::string& key, const std::vector<std::string>& allowed,
                      std::optional<int> def) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : " | ") + a;
  if (!present(key) || node_[key].IsNull()) {
    if (def) {
      defaults_.push_back(p + " = " + allowed[*def]);
      return *def;
    }
    problems_.add(p, "required key is missing (allowed " + list + ")");
    return -1;
  }
  const YAML::Node v = node_[key];
  if (v.IsScalar()) {
    for (std::size_t i = 0; i < allowed.size(); ++i)
      if (v.Scalar() == allowed[i]) return static_cast<int>(i);
  }
  problems_.add(p, "value " + describeNode(v) + " is not allowed; allowed " + list);
  return -1;
}

std::string MapReader::text(const std::string& key, std::optional<std::string> def) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key)) {
    if (def) return *def;
    problems_.add(p, "required key is missing");
    return {};
  }
  if (!node_[key].IsScalar()) {
    problems_.add(p, "expected text, got " + describeNode(node_[key]));
    return {};
  }
  return node_[key].Scalar();
}

std::uint64_t MapReader::unsignedInteger(const std::string& key, std::uint64_t def) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key)) {
    defaults_.push_back(p + " = " + std::to_string(def));
    return def;
  }
  try {
    return node_[key].as<std::uint64_t>();
  } catch (const YAML::Exception&) {
    problems_.add(p, "expected a non-negative integer, got " + describeNode(node_[key]));
    return def;
  }
}

bool MapReader::boolean(const std::string& key, std::optional<bool> def) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key) || node_[key].IsNull()) {
    if (def) {
      defaults_.push_back(p + " = " + (*def ? "true" : "false"));
      return *def;
    }
    problems_.add(p, "required key is missing (allowed true | false)");
    return false;
  }
  const YAML::Node v = node_[key];
  if (v.IsScalar() && (v.Scalar() == "true" || v.Scalar() == "false")) return v.Scalar() == "true";
  problems_.add(p, "value " + describeNode(v) + " is not allowed; allowed true | false");
  return false;
}

std::optional<MapReader> MapReader::child(const std::string& key, bool required) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key) || node_[key].IsNull()) {
    if (required) problems_.add(p, "required block is missing");
    return std::nullopt;
  }
  if (!node_[key].IsMap()) {
    problems_.add(p, "expected a mapping of keys, got " + describeNode(node_[key]));
    return std::nullopt;
  }
  return MapReader(node_[key], p, problems_, defaults_);
}

std::optional<YAML::Node> MapReader::list(const std::string& key, bool required) {
  known_.push_back(key);
  const std::string p = keyPath(key);
  if (!present(key) || node_[key].IsNull()) {
    if (required) problems_.add(p, "required list is missing");
    return std::nullopt;
  }
  if (!node_[key].IsSequence() || node_[key].size() == 0) {
    problems_.add(p, "expected a non-empty list, got " + describeNode(node_[key]));
    return std::nullopt;
  }
  return node_[key];
}

void MapReader::finish() {
  if (!node_.IsMap()) return;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string k = it->first.as<std::string>();
    if (std::find(known_.begin(), known_.end(), k) != known_.end()) continue;
    std::size_t bestD = 0;
    const std::string best = closestMatch(k, known_, &bestD);
    std::string msg = "unknown key";
    if (!best.empty() && bestD <= std::max<std::size_t>(3, k.size() / 3))
      msg += "; did you mean '" + best + "'?";
    else {
      msg += "; known keys here:";
      for (const auto& c : known_) msg += " " + c;
    }
    problems_.add(keyPath(k), msg);
  }
}

}  // namespace annulus::yamlio
