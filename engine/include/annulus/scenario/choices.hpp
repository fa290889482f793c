#pragma once
// The enumerated choices a scenario makes, without the schema: the physics' parameter structs
// name them (structure::SolverOptions, structure::StructureModel's builder) and need not include
// the scenario itself.

namespace annulus {

enum class LateralSupport { Centred, Free };
enum class RheologyModel { Newtonian, PowerLaw, Bingham, HerschelBulkley };
enum class Integrator { GeneralizedAlpha, ExplicitCentralDifference };
enum class LinearSolverPath { Recursive, Sparse };

}  // namespace annulus
