#include "annulus/telemetry/wits0.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

#include "annulus/core/error.hpp"
#include "annulus/units/units.hpp"

namespace annulus::telemetry {

namespace {

// Bounds against a hostile or broken feed: a line longer than this is garbage, and a packet
// with more items than this is closed as malformed.
constexpr std::size_t kMaxLine_bytes = 256;
constexpr std::size_t kMaxItems = 1024;

std::string_view trimmed(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

std::optional<Wits0Item> parseItem(std::string_view l) {
  if (l.size() < 4) return std::nullopt;
  for (int i = 0; i < 4; ++i)
    if (!std::isdigit(static_cast<unsigned char>(l[static_cast<std::size_t>(i)])))
      return std::nullopt;
  Wits0Item it;
  it.code = std::stoi(std::string(l.substr(0, 4)));
  it.value = std::string(trimmed(l.substr(4)));
  return it;
}

std::string unitFor(const std::string& mnemonic, Wits0Units u) {
  const auto* ch = units::findChannel(mnemonic);
  if (!ch) return "";
  if (mnemonic == "HKLA" || mnemonic == "WOBA") return u == Wits0Units::Metric ? "kdaN" : "klbf";
  return std::string(u == Wits0Units::Metric ? ch->metricUnit : ch->oilfieldUnit);
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

double recommendedRpm(const Prediction& p, double rpm) {
  const auto& w = p.risk.safeRpmWindows;
  if (w.empty()) return rpm;
  double best = rpm, dist = INFINITY;
  for (const RpmWindow& x : w) {
    if (rpm >= x.from_rpm && rpm <= x.to_rpm) return rpm;
    const double edge = rpm < x.from_rpm ? x.from_rpm : x.to_rpm;
    if (std::abs(edge - rpm) < dist) dist = std::abs(edge - rpm), best = edge;
  }
  return best;
}

}  // namespace

void Wits0Decoder::line(std::string_view raw, std::vector<Wits0Packet>& out) {
  const std::string_view l = trimmed(raw);
  if (l == "&&") {
    if (open_) ++malformed_;  // a packet without its "!!": dropped
    open_.emplace();
    return;
  }
  if (!open_) {
    if (!l.empty()) ++skipped_;
    return;
  }
  if (l == "!!") {
    out.push_back(std::move(*open_));
    open_.reset();
    return;
  }
  if (l.empty()) return;
  const auto item = parseItem(l);
  if (!item) {
    ++malformed_;
    return;
  }
  if (open_->items.size() >= kMaxItems) {
    ++malformed_;
    open_.reset();
    return;
  }
  open_->items.push_back(*item);
}

std::vector<Wits0Packet> Wits0Decoder::feed(std::string_view bytes) {
  std::vector<Wits0Packet> out;
  for (char c : bytes) {
    if (c == '\n' || c == '\r') {
      if (!pending_.empty()) line(pending_, out);
      pending_.clear();
      continue;
    }
    if (pending_.size() < kMaxLine_bytes) {
      pending_.push_back(c);
    } else if (pending_.size() == kMaxLine_bytes) {
      pending_.push_back('\x01');  // marks the line as too long: it parses as garbage
    }
  }
  return out;
}

std::string encodeWits0(const std::vector<Wits0Item>& items) {
  std::string s = "&&\r\n";
  for (const Wits0Item& it : items) {
    char code[8];
    std::snprintf(code, sizeof code, "%04d", it.code % 10000);
    s += code;
    s += it.value;
    s += "\r\n";
  }
  s += "!!\r\n";
  return s;
}

Wits0Map defaultWits0Map(Wits0Units u) {
  Wits0Map m;
  for (const auto& [code, mn] : std::vector<std::pair<int, const char*>>{{108, "DBTM"},
                                                                         {110, "DMEA"},
                                                                         {112, "BPOS"},
                                                                         {113, "ROPA"},
                                                                         {114, "HKLA"},
                                                                         {116, "WOBA"},
                                                                         {118, "TQA"},
                                                                         {120, "RPMA"},
                                                                         {121, "SPPA"},
                                                                         {130, "MFIA"}})
    m[code] = {mn, unitFor(mn, u)};
  return m;
}

Wits0Map wits0MapFromText(const std::string& yaml, Wits0Units u, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw InputError(source, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw InputError(source, "must be a mapping {\"RRII\": MNEMONIC, ...}");
  ProblemList problems;
  Wits0Map m;
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    const std::string mn = kv.second.IsScalar() ? kv.second.as<std::string>() : "";
    const bool digits = key.size() == 4 && std::all_of(key.begin(), key.end(), [](char c) {
                          return std::isdigit(static_cast<unsigned char>(c));
                        });
    if (!digits) {
      problems.add(source + ": " + key, "a key is RRII, four digits (record, item)");
      continue;
    }
    if (!units::findChannel(mn)) {
      problems.add(source + ": " + key, "'" + mn + "' is not a known mnemonic");
      continue;
    }
    m[std::stoi(key)] = {mn, unitFor(mn, u)};
  }
  problems.throwIfAny();
  return m;
}

Frame toFrame(const Wits0Packet& p, const Wits0Map& map, std::optional<std::int64_t> t) {
  Frame f;
  f.time_unix_ms = t;
  for (const Wits0Item& it : p.items) {
    const auto m = map.find(it.code);
    if (m == map.end()) continue;
    RawChannel c;
    c.mnemonic = m->second.mnemonic;
    c.unit = m->second.unit;
    if (!it.value.empty()) {
      double v = 0.0;
      const char* b = it.value.data();
      const char* e = b + it.value.size();
      if (*b == '+') ++b;
      const auto [ptr, ec] = std::from_chars(b, e, v);
      if (ec == std::errc() && ptr == e)
        c.value = v;
      else
        c.sourceNull = true;
    }
    f.channels.push_back(std::move(c));
  }
  return f;
}

std::optional<AdviceField> adviceFieldNamed(const std::string& n) {
  if (n == "predicted_torque") return AdviceField::PredictedTorque;
  if (n == "predicted_torque_sigma") return AdviceField::PredictedTorqueSigma;
  if (n == "friction_estimate") return AdviceField::FrictionEstimate;
  if (n == "resonance_risk_level") return AdviceField::ResonanceRiskLevel;
  if (n == "recommended_rpm") return AdviceField::RecommendedRpm;
  return std::nullopt;
}

std::string encodeAdvice(const Advisory& a, const std::map<int, AdviceField>& items, Wits0Units u) {
  const std::string torqueUnit = unitFor("TQA", u);
  auto torque = [&](double Nm) {
    return fixed(units::fromSI(Nm, torqueUnit, units::Quantity::Torque), 3);
  };
  std::vector<Wits0Item> out;
  for (const auto& [code, field] : items) {
    std::optional<std::string> v;
    const auto& p = a.prediction;
    switch (field) {
      case AdviceField::PredictedTorque:
        if (p) v = torque(p->frictionTorque_Nm.mean);
        break;
      case AdviceField::PredictedTorqueSigma:
        if (p) v = torque(p->frictionTorque_Nm.std);
        break;
      case AdviceField::FrictionEstimate:
        if (a.friction.newest) v = fixed(a.friction.newest->frictionCoefficient, 4);
        break;
      case AdviceField::ResonanceRiskLevel:
        if (p) v = std::to_string(static_cast<int>(p->risk.level) + 1);
        break;
      case AdviceField::RecommendedRpm:
        if (p) v = fixed(recommendedRpm(*p, a.point.rotarySpeed_rpm), 1);
        break;
    }
    if (v) out.push_back({code, *v});
  }
  return encodeWits0(out);
}

}  // namespace annulus::telemetry
