#include "annulus/run/physics_from_scenario.hpp"

#include <cmath>

#include "annulus/core/error.hpp"
#include "annulus/fluid/rheology.hpp"
#include "annulus/scenario/fluid_parameters.hpp"

namespace annulus {

using namespace annulus::structure;

BeamSection pipeSectionFromScenario(const Scenario& s, const DerivedQuantities& d) {
  const SectionProperties& sec = d.section;
  BeamSection b;
  b.length_m = s.string.length_m / s.string.elements;
  b.bendingStiffness_Nm2 = sec.bendingStiffness_Nm2;
  b.torsionalStiffness_Nm2 = sec.torsionalStiffness_Nm2;
  b.axialStiffness_N = sec.axialStiffness_N;
  b.massPerLength_kg_m = sec.steelMassPerLength_kg_m;
  b.polarInertiaPerLength_kg_m = sec.polarInertiaPerLength_kg_m;
  // Effective tension (docs/physics.md sec. 7, docs/design.md modal): the feed force compresses the
  // string; internal (pump) pressure lowers the effective tension by p_i A_i; annular gauge
  // pressure is taken as zero (returns at atmospheric pressure).
  double effectiveTension_N = -s.operation.feedForce_N;
  if (d.fluid) {
    b.lateralAddedMassPerLength_kg_m =
        d.fluid->internalMassPerLength_kg_m + d.fluid->annularAddedMassPerLength_kg_m;
    effectiveTension_N -= s.operation.pumpPressure_Pa * sec.boreArea_m2;
  }
  b.axialForce_N = effectiveTension_N;
  return b;
}

StructureModel structureModelFromScenario(const Scenario& s, const DerivedQuantities& d) {
  StructureModel m;
  const SectionProperties& sec = d.section;
  const int ne = s.string.elements;
  m.nodes = ne + 1;
  const double inc = s.well.inclination_deg * kPi / 180.0;
  const BeamSection b = pipeSectionFromScenario(s, d);
  m.elements.assign(ne, b);

  m.lateralWeight_N_m = d.buoyedWeightPerLength_N_m * std::sin(inc);
  m.axialWeight_N_m = d.buoyedWeightPerLength_N_m * std::cos(inc);
  m.topAxialForce_N = s.operation.feedForce_N;

  ContactLaw& c = m.contact;
  c.clearance_m = sec.radialClearance_m;
  c.outerRadius_m = sec.outerRadius_m;
  c.holeRadius_m = sec.holeRadius_m;
  c.hertzStiffness_N_m1_5 = d.contact.hertzStiffness_N_m1_5;
  c.damping_N_s_m3 = s.contact.dampingCoefficient_Ns_m3;
  c.dampingExponentVelocity = s.contact.dampingExponentVelocity;
  c.dampingExponentIndentation = s.contact.dampingExponentIndentation;
  c.frictionCoefficient = s.contact.frictionCoefficient;
  c.slipRegularisation_m_s = s.contact.slipRegularisation_m_s;

  m.drive.mode = DriveMode::PrescribedSpeed;
  m.drive.omega_rad_s = d.omega_rad_s;
  m.drive.rampTime_s = s.operation.rampTime_s;
  m.drive.sealTorque_Nm = s.operation.sealTorque_Nm;

  m.bit.axiallySupported = true;
  m.bit.weightOnBit_N = s.operation.feedForce_N;
  m.bit.frictionCoefficient = s.contact.bitFrictionCoefficient;
  m.bit.faceRadius_m = sec.holeRadius_m;

  m.lateralDampingRate_1_s =
      lateralDampingRateFor(0.05, s.string.length_m, sec.bendingStiffness_Nm2,
                            sec.steelMassPerLength_kg_m + b.lateralAddedMassPerLength_kg_m);

  using K = DofConstraint::Kind;
  m.constraints.push_back({0, kPhi, K::PrescribedSpin, 0.0});
  if (s.boundary.topLateral == LateralSupport::Centred) {
    m.constraints.push_back({0, kX, K::Fixed, 0.0});
    m.constraints.push_back({0, kY, K::Fixed, 0.0});
  }
  const int bitNode = m.bitNode();
  if (s.boundary.bitLateral == LateralSupport::Centred) {
    m.constraints.push_back({bitNode, kX, K::Fixed, 0.0});
    m.constraints.push_back({bitNode, kY, K::Fixed, 0.0});
  }
  m.constraints.push_back({bitNode, kZ, K::Fixed, 0.0});
  return m;
}

SolverOptions solverOptionsFromScenario(const Scenario& s) {
  SolverOptions o;
  o.integrator = s.simulation.integrator;
  o.linearSolver = s.simulation.linearSolver;
  o.rhoInfinity = s.simulation.rhoInfinity;
  return o;
}

coupling::CoupledModel coupledModelFromScenario(const Scenario& s, const DerivedQuantities& d) {
  if (!s.fluid || !d.fluid)
    throw InputError("fluid", "the coupled solver needs a fluid block in the scenario");
  const FluidSpec& f = *s.fluid;
  coupling::CoupledModel m;
  m.structureModel = structureModelFromScenario(s, d);
  // The structure carries only the fluid that moves with it (the bore's): the annulus's added
  // mass is the strips' own.
  const double internal = d.fluid->internalMassPerLength_kg_m;
  for (auto& e : m.structureModel.elements) e.lateralAddedMassPerLength_kg_m = internal;
  m.strips = f.strips;
  m.fluidProperties.density_kg_m3 = f.density_kg_m3;
  m.fluidProperties.rheology = rheologyFromSpec(f.rheology, f.density_kg_m3);
  // The strips' +z is the string's (downhole): the mud comes back up the annulus, along -z.
  m.fluidProperties.axialFlowRate_m3_s = -d.fluid->flowRate_m3_s;
  m.stripSection.innerRadius_m = d.section.outerRadius_m;
  m.stripSection.outerRadius_m = d.section.holeRadius_m;
  m.stripSection.spacing_m = f.particleSpacing_m;
  m.radialClearance_m = d.section.radialClearance_m;
  return m;
}

}  // namespace annulus
