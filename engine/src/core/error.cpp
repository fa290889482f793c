#include "annulus/core/error.hpp"

#include <charconv>
#include <cmath>
#include <exception>

namespace annulus {

namespace {
std::string joinProblems(const std::vector<InputProblem>& problems) {
  std::string out;
  for (const auto& p : problems) {
    if (!out.empty()) out += "; ";
    out += p.path.empty() ? p.message : p.path + ": " + p.message;
  }
  return out;
}
}  // namespace

InputError::InputError(std::vector<InputProblem> problems)
    : std::runtime_error(joinProblems(problems)), problems_(std::move(problems)) {}

InputError::InputError(std::string path, std::string message)
    : InputError(std::vector<InputProblem>{{std::move(path), std::move(message)}}) {}

void ProblemList::add(std::string path, std::string message) {
  problems_.push_back({std::move(path), std::move(message)});
}

bool ProblemList::requireFinite(const std::string& path, double value) {
  if (std::isfinite(value)) return true;
  add(path, "value " + formatNumber(value) + " is not a finite number");
  return false;
}

bool ProblemList::requireRange(const std::string& path, double value, double lo, double hi,
                               const std::string& unit, bool loExclusive, bool hiExclusive) {
  if (!requireFinite(path, value)) return false;
  const bool belowLo = loExclusive ? !(value > lo) : value < lo;
  const bool aboveHi = hiExclusive ? !(value < hi) : value > hi;
  if (!belowLo && !aboveHi) return true;
  // Built with append: GCC 12 reports a false -Wrestrict on chained operator+ here.
  std::string msg = "value ";
  msg.append(formatNumber(value)).append(" is out of range; allowed ");
  msg.append(loExclusive ? "(" : "[").append(formatNumber(lo)).append(", ");
  msg.append(formatNumber(hi)).append(hiExclusive ? ")" : "]");
  if (!unit.empty()) msg.append(" ").append(unit);
  add(path, std::move(msg));
  return false;
}

void ProblemList::throwIfAny() const {
  if (!problems_.empty()) throw InputError(problems_);
}

std::string formatNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, value);
  return std::string(buf, res.ptr);
}

double parseNumber(const std::string& field, const std::string& text) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw InputError(field, "'" + text + "' is not a number");
  return v;
}

}  // namespace annulus
