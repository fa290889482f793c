#pragma once
// The fluid's physics parameters from a scenario's fluid block: the one place the scenario schema
// turns into the plain structs the MPS solver takes (fluid/ itself never reads a scenario).
#include "annulus/fluid/rheology.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus {

// The rheology of a fluid block of density density_kg_m3: a Newtonian kinematic viscosity times
// the density; power-law and Herschel-Bulkley capped at 1000 K; Papanastasiou m = 1000 s.
fluid::Rheology rheologyFromSpec(const RheologySpec& spec, double density_kg_m3);

}  // namespace annulus
