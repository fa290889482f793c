#pragma once
// The one place a scenario becomes the reduced-order model's plain parameter structs: the
// features and soft-string baseline (rom/features.hpp), the closed-form modes (rom/modal.hpp) and
// the modal ROM (rom/modal_rom.hpp). Those headers take only the structs and never include the
// scenario schema; the physics' structs are built in annulus/run/physics_from_scenario.hpp.
#include "annulus/geometry/derived.hpp"
#include "annulus/rom/features.hpp"
#include "annulus/rom/modal.hpp"
#include "annulus/rom/modal_rom.hpp"
#include "annulus/scenario/scenario.hpp"
#include "annulus/structure/model.hpp"

namespace annulus::rom {

// The operating point's section, fluid regime numbers, loads, friction and averaging window.
FeatureParameters featureParametersFromScenario(const Scenario& s, const DerivedQuantities& d);

// The section, the fluid's mass per length, the loads and the lateral support of the scenario.
ModalParameters modalParametersFromScenario(const Scenario& s, const DerivedQuantities& d);

// The FE model the modal ROM is built on: the scenario's string (structureModelFromScenario) on a
// mesh of `elements` elements (the scenario's own count is for dynamics), loads of s.
structure::StructureModel modalModelFromScenario(const Scenario& s, int elements);

// The modal ROM's unit-load model of the base scenario (fluid density 1 kg/m3, options.elements
// elements) and its lateral support. Throws std::runtime_error without a fluid block.
ModalRomParameters modalRomParametersFromScenario(const Scenario& base,
                                                  const ModalRomOptions& options);
ModalRom modalRomFromScenario(const Scenario& base, const ModalRomOptions& options);

// Effective tension (tension positive) that the modal ROM is queried at, as the structure module
// defines it (docs/physics.md sec. 7, Lubinski): -F_feed - p A_i, the pressure term only when the
// scenario has fluid loading.
double effectiveTensionFromScenario_N(const Scenario& s, const DerivedQuantities& d);

}  // namespace annulus::rom
