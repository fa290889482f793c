#include "annulus/geometry/derived.hpp"

#include <algorithm>
#include <cmath>

namespace annulus {

namespace {

// Apparent kinematic viscosity used for regime numbers: the Newtonian value, or the
// generalised-Newtonian viscosity at the nominal Couette shear rate omega R2 / c.
double referenceViscosity(const FluidSpec& f, double shearRate_1_s) {
  const RheologySpec& r = f.rheology;
  const double gd = std::max(shearRate_1_s, 1e-3);
  double mu_Pa_s = 0;
  switch (r.model) {
    case RheologyModel::Newtonian:
      return r.kinematicViscosity_m2_s;
    case RheologyModel::PowerLaw:
      mu_Pa_s = r.consistencyIndex_Pa_sn * std::pow(gd, r.flowBehaviourIndex - 1.0);
      break;
    case RheologyModel::Bingham:
      mu_Pa_s = r.plasticViscosity_Pa_s + r.yieldStress_Pa / gd;
      break;
    case RheologyModel::HerschelBulkley:
      mu_Pa_s = r.consistencyIndex_Pa_sn * std::pow(gd, r.flowBehaviourIndex - 1.0) +
                r.yieldStress_Pa / gd;
      break;
  }
  return mu_Pa_s / f.density_kg_m3;
}

}  // namespace

DerivedQuantities derive(const Scenario& s) {
  DerivedQuantities d;
  SectionProperties& sec = d.section;
  sec.holeRadius_m = 0.5 * s.well.holeDiameter_m;
  sec.outerRadius_m = 0.5 * s.string.outerDiameter_m;
  sec.innerRadius_m = 0.5 * s.string.innerDiameter_m;
  const double R1 = sec.holeRadius_m, R2 = sec.outerRadius_m, Ri = sec.innerRadius_m;
  sec.radialClearance_m = R1 - R2;
  sec.steelArea_m2 = kPi * (R2 * R2 - Ri * Ri);
  sec.boreArea_m2 = kPi * Ri * Ri;
  sec.outerArea_m2 = kPi * R2 * R2;
  sec.secondMoment_m4 = 0.25 * kPi * (std::pow(R2, 4) - std::pow(Ri, 4));
  sec.polarMoment_m4 = 2.0 * sec.secondMoment_m4;
  const ElasticMaterial& m = s.string.material;
  sec.shearModulus_Pa = m.youngsModulus_Pa / (2.0 * (1.0 + m.poissonRatio));
  sec.bendingStiffness_Nm2 = m.youngsModulus_Pa * sec.secondMoment_m4;
  sec.torsionalStiffness_Nm2 = sec.shearModulus_Pa * sec.polarMoment_m4;
  sec.axialStiffness_N = m.youngsModulus_Pa * sec.steelArea_m2;
  sec.steelMassPerLength_kg_m = m.density_kg_m3 * sec.steelArea_m2;
  sec.polarInertiaPerLength_kg_m = m.density_kg_m3 * sec.polarMoment_m4;

  // Contact: internal cylinder-in-bore contact as an equivalent convex radius (docs/physics.md sec.
  // 3).
  ContactProperties& c = d.contact;
  c.equivalentRadius_m = 1.0 / (1.0 / R2 - 1.0 / R1);
  const ElasticMaterial& fm = s.well.formation;
  c.effectiveModulus_Pa = 1.0 / ((1.0 - m.poissonRatio * m.poissonRatio) / m.youngsModulus_Pa +
                                 (1.0 - fm.poissonRatio * fm.poissonRatio) / fm.youngsModulus_Pa);
  c.hertzStiffness_N_m1_5 = 4.0 / 3.0 * c.effectiveModulus_Pa * std::sqrt(c.equivalentRadius_m);

  d.omega_rad_s = s.operation.rotarySpeed_rpm * 2.0 * kPi / 60.0;

  const double rhoF = s.fluid ? s.fluid->density_kg_m3 : 0.0;
  d.dryWeightPerLength_N_m = sec.steelMassPerLength_kg_m * kGravity_m_s2;
  d.buoyedWeightPerLength_N_m =
      (m.density_kg_m3 * sec.steelArea_m2 + rhoF * sec.boreArea_m2 - rhoF * sec.outerArea_m2) *
      kGravity_m_s2;
  // Lateral weight component (inclination from vertical): sin(inc) of the buoyed weight.
  const double lateralWeight_N_m =
      d.buoyedWeightPerLength_N_m * std::sin(s.well.inclination_deg * kPi / 180.0);
  const double mu = s.contact.frictionCoefficient;
  d.softStringTorque_Nm = mu * lateralWeight_N_m * s.string.length_m * R2;
  d.slidingSoftStringTorque_Nm = d.softStringTorque_Nm / std::sqrt(1.0 + mu * mu);
  d.eulerBucklingLoad_N =
      kPi * kPi * sec.bendingStiffness_Nm2 / (s.string.length_m * s.string.length_m);

  if (s.fluid) {
    FluidLoading f;
    f.internalMassPerLength_kg_m = rhoF * sec.boreArea_m2;
    f.confinementCoefficient = (R1 * R1 + R2 * R2) / (R1 * R1 - R2 * R2);
    f.annularAddedMassPerLength_kg_m = f.confinementCoefficient * rhoF * sec.outerArea_m2;
    f.flowRate_m3_s = s.fluid->flowRate_L_min * 1e-3 / 60.0;
    f.annularArea_m2 = kPi * (R1 * R1 - R2 * R2);
    f.annularMeanVelocity_m_s = f.flowRate_m3_s / f.annularArea_m2;
    const double cgap = sec.radialClearance_m;
    const double shearRate = std::abs(d.omega_rad_s) * R2 / cgap;
    f.referenceKinematicViscosity_m2_s = referenceViscosity(*s.fluid, shearRate);
    const double nu = f.referenceKinematicViscosity_m2_s;
    if (nu > 0) {
      f.couetteReynolds = std::abs(d.omega_rad_s) * R2 * cgap / nu;
      f.taylorNumber = d.omega_rad_s * d.omega_rad_s * R2 * std::pow(cgap, 3) / (nu * nu);
      f.axialReynolds = f.annularMeanVelocity_m_s * 2.0 * cgap / nu;
    }
    f.taylorVorticesExpected = f.taylorNumber > 1700.0;
    d.fluid = f;
  }
  return d;
}

double sommerfeldNumber(const Scenario& s, const DerivedQuantities& d) {
  if (!d.fluid || !s.fluid) return 0.0;
  const double R2 = d.section.outerRadius_m, c = d.section.radialClearance_m;
  const double lateralWeight_N_m =
      std::abs(d.buoyedWeightPerLength_N_m * std::sin(s.well.inclination_deg * kPi / 180.0));
  const double load_Pa = std::max(lateralWeight_N_m, 1e-9) / (2.0 * R2);
  const double dynamicViscosity_Pa_s =
      s.fluid->density_kg_m3 * d.fluid->referenceKinematicViscosity_m2_s;
  const double speed_rev_s = std::abs(d.omega_rad_s) / (2.0 * kPi);
  return dynamicViscosity_Pa_s * speed_rev_s / load_Pa * (R2 / c) * (R2 / c);
}

}  // namespace annulus
