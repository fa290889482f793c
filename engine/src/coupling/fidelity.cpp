#include "annulus/coupling/fidelity.hpp"

#include <array>
#include <utility>

#include "annulus/core/error.hpp"

namespace annulus {
namespace {

constexpr std::array<std::pair<Fidelity, const char*>, 4> kFidelityNames = {{
    {Fidelity::AsGiven, "as_given"},
    {Fidelity::Calibration, "calibration"},
    {Fidelity::Standard, "standard"},
    {Fidelity::Fine, "fine"},
}};

constexpr std::array<std::pair<FluidCoupling, const char*>, 2> kFluidCouplingNames = {{
    {FluidCoupling::TwoWay, "two-way"},
    {FluidCoupling::AddedMassOnly, "added-mass"},
}};

template <class Table>
std::string choices(const Table& table) {
  std::string out;
  for (const auto& [value, name] : table) out += (out.empty() ? "" : " | ") + std::string(name);
  return out;
}

}  // namespace

const char* toString(Fidelity f) {
  for (const auto& [value, name] : kFidelityNames)
    if (value == f) return name;
  return "?";
}

const char* toString(FluidCoupling c) {
  for (const auto& [value, name] : kFluidCouplingNames)
    if (value == c) return name;
  return "?";
}

std::optional<Fidelity> fidelityFromString(std::string_view name) {
  for (const auto& [value, n] : kFidelityNames)
    if (name == n) return value;
  return std::nullopt;
}

std::optional<FluidCoupling> fluidCouplingFromString(std::string_view name) {
  for (const auto& [value, n] : kFluidCouplingNames)
    if (name == n) return value;
  return std::nullopt;
}

Fidelity parseFidelity(std::string_view value, const std::string& field) {
  if (const auto f = fidelityFromString(value)) return *f;
  throw InputError(field, "'" + std::string(value) + "' is not one of " + choices(kFidelityNames));
}

FluidCoupling parseFluidModel(std::string_view value, const std::string& field) {
  if (const auto c = fluidCouplingFromString(value)) return *c;
  throw InputError(field,
                   "'" + std::string(value) + "' is not one of " + choices(kFluidCouplingNames));
}

bool isTwoWayFluidModelText(std::string_view summaryFluidModel) {
  return summaryFluidModel.rfind(toString(FluidCoupling::TwoWay), 0) == 0;
}

}  // namespace annulus
