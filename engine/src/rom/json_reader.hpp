#pragma once
// Typed reads of a parsed JSON artifact that collect problems with their JSON path instead of
// throwing at the first one (model.cpp, model_levels.cpp).
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "annulus/core/error.hpp"

namespace annulus::rom::detail {

using nlohmann::json;

class Reader {
 public:
  explicit Reader(ProblemList& problems) : p_(problems) {}

  const json* member(const json& j, const std::string& path, const char* key) {
    if (!j.is_object() || !j.contains(key)) {
      p_.add(join(path, key), "missing");
      return nullptr;
    }
    return &j.at(key);
  }
  double number(const json& j, const std::string& path, const char* key) {
    const json* v = member(j, path, key);
    return v ? number(*v, join(path, key)) : NAN;
  }
  double number(const json& v, const std::string& path) {
    if (!v.is_number()) {
      p_.add(path, "must be a number");
      return NAN;
    }
    const double x = v.get<double>();
    if (!std::isfinite(x)) p_.add(path, "must be finite");
    return x;
  }
  std::string string(const json& j, const std::string& path, const char* key) {
    const json* v = member(j, path, key);
    if (!v) return {};
    if (!v->is_string()) {
      p_.add(join(path, key), "must be a string");
      return {};
    }
    return v->get<std::string>();
  }
  std::vector<double> numbers(const json& j, const std::string& path, const char* key,
                              std::size_t expected) {
    const json* v = member(j, path, key);
    if (!v) return {};
    return numbers(*v, join(path, key), expected);
  }
  std::vector<double> numbers(const json& v, const std::string& path, std::size_t expected) {
    std::vector<double> out;
    if (!v.is_array()) {
      p_.add(path, "must be an array of numbers");
      return out;
    }
    if (expected && v.size() != expected)
      p_.add(path,
             "has " + std::to_string(v.size()) + " entries, expected " + std::to_string(expected));
    for (std::size_t i = 0; i < v.size(); ++i)
      out.push_back(number(v[i], path + "[" + std::to_string(i) + "]"));
    return out;
  }
  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

 private:
  ProblemList& p_;
};

}  // namespace annulus::rom::detail
