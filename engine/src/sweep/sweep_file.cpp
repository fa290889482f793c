// The sweep file's schema, checked like a scenario file: every problem collected with its key
// path, an unknown key with the nearest known one, each value in the key's unit.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "annulus/core/did_you_mean.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/sweep/sweep.hpp"

namespace annulus::sweep {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kSweepFields = {"name", "base", "key", "values", "mode", "study"};

std::string describe(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::vector<std::string> operatingPointKeys() {
  std::vector<std::string> keys;
  for (const auto& f : rom::operatingPointFields()) keys.emplace_back(f.key);
  return keys;
}

YAML::Node readRoot(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open sweep file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap())
    throw InputError(path, "a sweep file is a YAML mapping of the keys " +
                               join(kSweepFields, ", ") + "; got " + describe(root));
  return root;
}

void checkKeys(const YAML::Node& root, ProblemList& problems) {
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string k = it->first.Scalar();
    if (std::find(kSweepFields.begin(), kSweepFields.end(), k) != kSweepFields.end()) continue;
    problems.add(k, "unknown key; did you mean '" + closestMatch(k, kSweepFields) +
                        "'? (known keys of a sweep file: " + join(kSweepFields, ", ") + ")");
  }
}

// A scalar key's text; nothing (and a problem when required) when it is absent or not text.
std::optional<std::string> scalar(const YAML::Node& root, const std::string& field, bool required,
                                  const std::string& what, ProblemList& problems) {
  const YAML::Node n = root[field];
  if (!n.IsDefined() || n.IsNull()) {
    if (required) problems.add(field, "required key is missing (" + what + ")");
    return std::nullopt;
  }
  if (!n.IsScalar() || n.Scalar().empty()) {
    problems.add(field, "expected " + what + ", got " + describe(n));
    return std::nullopt;
  }
  return n.Scalar();
}

void readBase(const YAML::Node& root, const std::string& path, SweepFile& f,
              ProblemList& problems) {
  const auto base = scalar(root, "base", true,
                           "the scenario file it varies, relative to the sweep file", problems);
  if (!base) return;
  const fs::path p =
      fs::path(*base).is_absolute() ? fs::path(*base) : fs::path(path).parent_path() / *base;
  f.base = p.lexically_normal();
  std::error_code ec;
  f.pointsCheckable = fs::is_regular_file(f.base, ec);
  if (!f.pointsCheckable)
    problems.add("base", "value '" + *base + "' names no scenario file (looked for " +
                             f.base.string() + ")");
}

void readKey(const YAML::Node& root, SweepFile& f, ProblemList& problems) {
  const std::vector<std::string> keys = operatingPointKeys();
  const auto key =
      scalar(root, "key", true, "an operating-point key: " + join(keys, " | "), problems);
  if (!key) {
    f.pointsCheckable = false;
    return;
  }
  f.key = *key;
  if (rom::operatingPointFieldIndex(f.key) < 0) {
    f.pointsCheckable = false;
    problems.add("key", "value '" + f.key + "' is not an operating-point key; did you mean '" +
                            rom::closestOperatingPointKey(f.key) + "'? (allowed " +
                            join(keys, " | ") + ")");
  }
}

void readValues(const YAML::Node& root, SweepFile& f, ProblemList& problems) {
  const YAML::Node values = root["values"];
  if (!values.IsDefined() || values.IsNull()) {
    problems.add("values",
                 "required key is missing (a non-empty list of numbers in the key's unit)");
    return;
  }
  if (!values.IsSequence() || values.size() == 0) {
    problems.add("values",
                 "expected a non-empty list of numbers in the key's unit, got " +
                     (values.IsSequence() ? std::string("an empty list") : describe(values)));
    return;
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string field = "values[" + std::to_string(i) + "]";
    if (!values[i].IsScalar()) {
      problems.add(field, "expected a number, got " + describe(values[i]));
      continue;
    }
    try {
      const double v = parseNumber(field, values[i].Scalar());
      for (std::size_t j = 0; j < f.values.size(); ++j)
        if (f.values[j] == v)
          problems.add(field, "value " + formatNumber(v) + " repeats an earlier value");
      f.values.push_back(v);
      f.valueFields.push_back(i);
    } catch (const InputError& e) {
      for (const auto& p : e.problems())
        problems.add(p.path, p.message + " (a finite number in the key's unit)");
    }
  }
}

}  // namespace

const char* toString(SweepMode m) { return m == SweepMode::Modal ? "modal" : "simulate"; }

SweepFile loadSweepFile(const std::string& path, ProblemList& problems) {
  const YAML::Node root = readRoot(path);
  checkKeys(root, problems);
  SweepFile f;
  f.name = scalar(root, "name", true, "the sweep's name", problems).value_or("");
  f.study = scalar(root, "study", false, "text: what the study reports", problems).value_or("");
  readBase(root, path, f, problems);
  readKey(root, f, problems);
  if (const auto mode = scalar(root, "mode", false, "simulate | modal", problems)) {
    if (*mode == "modal")
      f.mode = SweepMode::Modal;
    else if (*mode != "simulate")
      problems.add("mode", "value '" + *mode + "' is not allowed; allowed simulate | modal");
  }
  readValues(root, f, problems);
  return f;
}

}  // namespace annulus::sweep
