#include "annulus/rom/parameters_from_scenario.hpp"

#include <stdexcept>

#include "annulus/run/physics_from_scenario.hpp"

namespace annulus::rom {

FeatureParameters featureParametersFromScenario(const Scenario& s, const DerivedQuantities& d) {
  FeatureParameters p;
  p.sommerfeldNumber = sommerfeldNumber(s, d);
  p.hasFluidLoading = d.fluid.has_value();
  if (d.fluid) {
    p.taylorNumber = d.fluid->taylorNumber;
    p.axialReynolds = d.fluid->axialReynolds;
  }
  p.boreArea_m2 = d.section.boreArea_m2;
  p.eulerBucklingLoad_N = d.eulerBucklingLoad_N;
  p.buoyedWeightPerLength_N_m = d.buoyedWeightPerLength_N_m;
  p.omega_rad_s = d.omega_rad_s;
  p.slidingSoftStringTorque_Nm = d.slidingSoftStringTorque_Nm;
  p.hasFluid = s.fluid.has_value();
  if (s.fluid) p.fluidDensity_kg_m3 = s.fluid->density_kg_m3;
  p.steelDensity_kg_m3 = s.string.material.density_kg_m3;
  p.steelYoungsModulus_Pa = s.string.material.youngsModulus_Pa;
  p.formationYoungsModulus_Pa = s.well.formation.youngsModulus_Pa;
  p.frictionCoefficient = s.contact.frictionCoefficient;
  p.feedForce_N = s.operation.feedForce_N;
  p.pumpPressure_Pa = s.operation.pumpPressure_Pa;
  p.sealTorque_Nm = s.operation.sealTorque_Nm;
  p.inclination_deg = s.well.inclination_deg;
  p.length_m = s.string.length_m;
  p.endTime_s = s.simulation.endTime_s;
  p.averagingStart_s = s.simulation.averagingStart_s;
  return p;
}

ModalParameters modalParametersFromScenario(const Scenario& s, const DerivedQuantities& d) {
  const SectionProperties& sec = d.section;
  ModalParameters p;
  p.length_m = s.string.length_m;
  p.steelMassPerLength_kg_m = sec.steelMassPerLength_kg_m;
  p.bendingStiffness_Nm2 = sec.bendingStiffness_Nm2;
  p.torsionalStiffness_Nm2 = sec.torsionalStiffness_Nm2;
  p.polarInertiaPerLength_kg_m = sec.polarInertiaPerLength_kg_m;
  p.axialStiffness_N = sec.axialStiffness_N;
  p.boreArea_m2 = sec.boreArea_m2;
  p.hasFluidLoading = d.fluid.has_value();
  if (d.fluid) {
    p.internalMassPerLength_kg_m = d.fluid->internalMassPerLength_kg_m;
    p.annularAddedMassPerLength_kg_m = d.fluid->annularAddedMassPerLength_kg_m;
  }
  p.feedForce_N = s.operation.feedForce_N;
  p.pumpPressure_Pa = s.operation.pumpPressure_Pa;
  p.supportStiffness_N_m2 = s.modal.supportStiffness_N_m2;
  return p;
}

structure::StructureModel modalModelFromScenario(const Scenario& s, int elements) {
  Scenario m = s;
  m.string.elements = elements;
  return structureModelFromScenario(m, derive(m));
}

ModalRomParameters modalRomParametersFromScenario(const Scenario& base,
                                                  const ModalRomOptions& options) {
  Scenario unit = base;
  if (!unit.fluid) throw std::runtime_error("modal ROM: the base scenario needs a fluid block");
  unit.fluid->density_kg_m3 = 1.0;
  ModalRomParameters p;
  p.unitModel = modalModelFromScenario(unit, options.elements);
  p.supportStiffness_N_m2 = base.modal.supportStiffness_N_m2;
  p.supportAngle_deg = base.modal.supportAngle_deg;
  return p;
}

ModalRom modalRomFromScenario(const Scenario& base, const ModalRomOptions& options) {
  return ModalRom(modalRomParametersFromScenario(base, options), options);
}

double effectiveTensionFromScenario_N(const Scenario& s, const DerivedQuantities& d) {
  // Same definition as structure::pipeSection (docs/physics.md sec. 7, Lubinski effective tension).
  double t = -s.operation.feedForce_N;
  if (d.fluid) t -= s.operation.pumpPressure_Pa * d.section.boreArea_m2;
  return t;
}

}  // namespace annulus::rom
