#pragma once
// Reading validated YAML input (scenario and well files): key paths, ranges, field units at the
// edge ("3 in", "9.5 ppg" converted to the key's own unit), did-you-mean for unknown keys.
// Private to the engine (yaml-cpp is not part of the installed interface).
#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <vector>

#include "annulus/core/error.hpp"
#include "annulus/units/units.hpp"

namespace annulus::yamlio {

// "'text'", "a list", "a mapping" or "null", for messages.
std::string describeNode(const YAML::Node& n);
// The whole of s as a number (YAML 1.2 spellings of the non-finite values included).
bool parseDouble(const std::string& s, double& out);

// The quantity and unit a key's name ends in ("_kg_m3" -> density in kg/m3), when it has one.
struct KeyUnit {
  units::Quantity quantity;
  const char* symbol;
};
std::optional<KeyUnit> keyUnit(const std::string& key);

// A scalar node as a number in `unit` of `quantity`: a plain number is taken as already in that
// unit, "<number> <symbol>" is converted. Reports to problems and returns nothing otherwise
// (a non-finite number is returned as is, for the caller's range check to report).
std::optional<double> scalarInUnit(const YAML::Node& v, const std::string& path,
                                   std::optional<KeyUnit> ku, ProblemList& problems);

// Reads one YAML mapping, remembering which keys were used so that the rest can be reported.
class MapReader {
 public:
  MapReader(YAML::Node node, std::string path, ProblemList& problems,
            std::vector<std::string>& defaults);

  std::string keyPath(const std::string& key) const;
  bool present(const std::string& key) const;

  double number(const std::string& key, double lo, double hi, const std::string& unit,
                std::optional<double> def, bool loEx = false, bool hiEx = false);
  int integer(const std::string& key, int lo, int hi, std::optional<int> def);
  // One of `allowed`; returns the index into allowed (or -1 after reporting a problem).
  int choice(const std::string& key, const std::vector<std::string>& allowed,
             std::optional<int> def);
  std::string text(const std::string& key, std::optional<std::string> def);
  std::uint64_t unsignedInteger(const std::string& key, std::uint64_t def);
  bool boolean(const std::string& key, std::optional<bool> def);
  // A nested mapping; nullopt (after reporting, if required) when absent or not a map.
  std::optional<MapReader> child(const std::string& key, bool required);
  // A nested list; nullopt (after reporting, if required) when absent or not a non-empty list.
  std::optional<YAML::Node> list(const std::string& key, bool required);
  // Every key not read is an error, with the nearest known key as a suggestion.
  void finish();

  ProblemList& problems() { return problems_; }
  std::vector<std::string>& defaults() { return defaults_; }

 private:
  YAML::Node node_;
  std::string path_;
  ProblemList& problems_;
  std::vector<std::string>& defaults_;
  std::vector<std::string> known_;
};

}  // namespace annulus::yamlio
