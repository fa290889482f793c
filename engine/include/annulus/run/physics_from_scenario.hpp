#pragma once
// The one place a scenario becomes the physics' plain parameter structs: the structure's model
// and solver options, the coupled run's strips. The physics headers (structure/, coupling/) take
// only these structs and never include the scenario schema.
#include "annulus/coupling/coupled_solver.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/structure/model.hpp"
#include "annulus/structure/solver.hpp"

namespace annulus {

// The chain of the scenario's string: uniform pipe, top-drive speed ramp, feed force at the top,
// bit on rock, ends laterally centred or free (boundary block), buoyancy and added mass when the
// scenario has fluid ("added-mass+buoyancy only" fluid model).
structure::StructureModel structureModelFromScenario(const Scenario& s, const DerivedQuantities& d);

// The section of the scenario's pipe (added mass when the scenario has fluid), with its effective
// tension as axial force.
structure::BeamSection pipeSectionFromScenario(const Scenario& s, const DerivedQuantities& d);

// The integrator, linear solver and spectral radius of the simulation block.
structure::SolverOptions solverOptionsFromScenario(const Scenario& s);

// A two-way coupled run of the scenario: the structure carries only the bore's fluid, the strips
// the annulus. Throws InputError("fluid") for a scenario without a fluid block.
coupling::CoupledModel coupledModelFromScenario(const Scenario& s, const DerivedQuantities& d);

}  // namespace annulus
