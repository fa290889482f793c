#pragma once
// The two choices that decide what a run of a scenario costs, by their public names (CLI flags,
// recomputation requests, calibration backends, sweep files): the fluid model and the fidelity
// preset. Names are written and parsed here only.
#include <optional>
#include <string>
#include <string_view>

namespace annulus {

enum class FluidCoupling {
  TwoWay,         // "two-way": MPS strips, iterated interface (the default with a fluid block)
  AddedMassOnly,  // "added-mass": buoyancy + potential-flow added mass; no film forces
};

// Fidelity presets for recomputation and calibration: what a run may cost.
enum class Fidelity { AsGiven, Calibration, Standard, Fine };

const char* toString(Fidelity f);       // as_given | calibration | standard | fine
const char* toString(FluidCoupling c);  // two-way | added-mass

// The value by its name; nothing when the name is none of them.
std::optional<Fidelity> fidelityFromString(std::string_view name);
std::optional<FluidCoupling> fluidCouplingFromString(std::string_view name);

// As above, or InputError(field, "'value' is not one of ...") listing the names.
Fidelity parseFidelity(std::string_view value, const std::string& field);
FluidCoupling parseFluidModel(std::string_view value, const std::string& field);

// summary.json's solver.fluid_model ("two-way MPS strips", "added-mass+buoyancy only",
// "none (dry)") starts with the name of the coupling that ran.
bool isTwoWayFluidModelText(std::string_view summaryFluidModel);

}  // namespace annulus
