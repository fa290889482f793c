#include "annulus/structure/model.hpp"

#include <cmath>

namespace annulus::structure {

double StructureModel::length_m() const {
  double L = 0;
  for (const BeamSection& e : elements) L += e.length_m;
  return L;
}

double StructureModel::nodeTributaryLength_m(int node) const {
  double l = 0;
  if (node > 0) l += 0.5 * elements[node - 1].length_m;
  if (node < nodes - 1) l += 0.5 * elements[node].length_m;
  return l;
}

double lateralDampingRateFor(double zeta, double length_m, double bendingStiffness_Nm2,
                             double massPerLength_kg_m) {
  // c/m = 2 zeta omega_1 with omega_1 = (pi/L)^2 sqrt(EI/m), pinned-pinned (docs/physics.md sec.
  // 7).
  const double omega1 =
      kPi * kPi / (length_m * length_m) * std::sqrt(bendingStiffness_Nm2 / massPerLength_kg_m);
  return 2.0 * zeta * omega1;
}

double driveOmega_rad_s(const DriveSpec& d, double t_s) {
  if (d.rampTime_s <= 0 || t_s >= d.rampTime_s) return d.omega_rad_s;
  return d.omega_rad_s * std::max(t_s, 0.0) / d.rampTime_s;
}

double drivePhi_rad(const DriveSpec& d, double t_s) {
  // Integral of the linear ramp: omega t^2 / (2 T) during the ramp, then omega (t - T/2).
  if (t_s <= 0) return 0;
  if (d.rampTime_s <= 0) return d.omega_rad_s * t_s;
  if (t_s < d.rampTime_s) return 0.5 * d.omega_rad_s * t_s * t_s / d.rampTime_s;
  return d.omega_rad_s * (t_s - 0.5 * d.rampTime_s);
}

StructureModel makeUniformChain(int elements, double length_m, const BeamSection& section) {
  StructureModel m;
  m.nodes = elements + 1;
  BeamSection b = section;
  b.length_m = length_m / elements;
  m.elements.assign(elements, b);
  m.contact.enabled = false;
  m.lateralDampingRate_1_s = 0;
  return m;
}

BeamSection pipeSection(const Scenario& s, const DerivedQuantities& d) {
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

StructureModel StructureModel::fromScenario(const Scenario& s, const DerivedQuantities& d) {
  StructureModel m;
  const SectionProperties& sec = d.section;
  const int ne = s.string.elements;
  m.nodes = ne + 1;
  const double inc = s.well.inclination_deg * kPi / 180.0;
  const BeamSection b = pipeSection(s, d);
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

}  // namespace annulus::structure
