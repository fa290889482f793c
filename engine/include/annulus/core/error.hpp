#pragma once
// One error type for bad input anywhere (file, CLI, RPC, telemetry): every problem names the
// field (its key path), the value it had and what is allowed.
#include <stdexcept>
#include <string>
#include <vector>

namespace annulus {

struct InputProblem {
  std::string path;     // key path, e.g. "string.outer_diameter_m" or "telemetry.RPMA.unit"
  std::string message;  // what is wrong, with the value and the allowed range
};

class InputError : public std::runtime_error {
 public:
  explicit InputError(std::vector<InputProblem> problems);
  InputError(std::string path, std::string message);
  const std::vector<InputProblem>& problems() const noexcept { return problems_; }

 private:
  std::vector<InputProblem> problems_;
};

// Collects problems so that a whole input is checked before anything is reported.
class ProblemList {
 public:
  void add(std::string path, std::string message);
  // Checks lo <= value <= hi (or strict bounds) and that value is finite; returns true when ok.
  bool requireRange(const std::string& path, double value, double lo, double hi,
                    const std::string& unit, bool loExclusive = false, bool hiExclusive = false);
  bool requireFinite(const std::string& path, double value);
  bool empty() const noexcept { return problems_.empty(); }
  const std::vector<InputProblem>& problems() const noexcept { return problems_; }
  // Throws InputError with everything collected, if anything was.
  void throwIfAny() const;

 private:
  std::vector<InputProblem> problems_;
};

// Formats a double the way messages show it (shortest round-trip form).
std::string formatNumber(double value);

// The whole of `text` as a finite number, or InputError(field, "'text' is not a number").
double parseNumber(const std::string& field, const std::string& text);

}  // namespace annulus
