#include "annulus/fluid/rheology.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annulus/core/error.hpp"

namespace annulus::fluid {

namespace {
// Below this shear rate the power-law term is evaluated at the floor; the cap bounds it anyway.
constexpr double kShearRateFloor_1_s = 1.0e-9;

double regularisedYield(double yieldStress_Pa, double m_s, double gammaDot_1_s) {
  // Papanastasiou: tau_y (1 - exp(-m g)) / g  ->  tau_y m as g -> 0.
  const double mg = m_s * gammaDot_1_s;
  if (mg < 1.0e-8) return yieldStress_Pa * m_s;
  return yieldStress_Pa * (-std::expm1(-mg)) / gammaDot_1_s;
}
}  // namespace

double Rheology::apparentViscosity_Pa_s(double shearRate_1_s) const {
  const double g = std::max(std::abs(shearRate_1_s), kShearRateFloor_1_s);
  double mu = 0.0;
  switch (kind) {
    case RheologyKind::Newtonian:
      return viscosity_Pa_s;
    case RheologyKind::PowerLaw:
      mu = consistency_Pa_sn * std::pow(g, flowIndex - 1.0);
      break;
    case RheologyKind::Bingham:
      mu = viscosity_Pa_s + regularisedYield(yieldStress_Pa, regularisation_s, g);
      break;
    case RheologyKind::HerschelBulkley:
      mu = consistency_Pa_sn * std::pow(g, flowIndex - 1.0) +
           regularisedYield(yieldStress_Pa, regularisation_s, g);
      break;
  }
  return std::min(mu, maxViscosity_Pa_s);
}

void Rheology::validate(const std::string& path) const {
  ProblemList p;
  const double inf = std::numeric_limits<double>::infinity();
  switch (kind) {
    case RheologyKind::Newtonian:
      p.requireRange(path + ".viscosity_Pa_s", viscosity_Pa_s, 0.0, inf, "Pa s", true);
      break;
    case RheologyKind::PowerLaw:
      p.requireRange(path + ".consistency_Pa_sn", consistency_Pa_sn, 0.0, inf, "Pa s^n", true);
      p.requireRange(path + ".flowIndex", flowIndex, 0.05, 3.0, "");
      break;
    case RheologyKind::Bingham:
      p.requireRange(path + ".viscosity_Pa_s", viscosity_Pa_s, 0.0, inf, "Pa s", true);
      p.requireRange(path + ".yieldStress_Pa", yieldStress_Pa, 0.0, inf, "Pa");
      p.requireRange(path + ".regularisation_s", regularisation_s, 0.0, inf, "s", true);
      break;
    case RheologyKind::HerschelBulkley:
      p.requireRange(path + ".consistency_Pa_sn", consistency_Pa_sn, 0.0, inf, "Pa s^n", true);
      p.requireRange(path + ".flowIndex", flowIndex, 0.05, 3.0, "");
      p.requireRange(path + ".yieldStress_Pa", yieldStress_Pa, 0.0, inf, "Pa");
      p.requireRange(path + ".regularisation_s", regularisation_s, 0.0, inf, "s", true);
      break;
  }
  p.requireRange(path + ".maxViscosity_Pa_s", maxViscosity_Pa_s, 0.0, inf, "Pa s", true);
  p.throwIfAny();
}

Rheology Rheology::newtonian(double viscosity_Pa_s) {
  Rheology r;
  r.kind = RheologyKind::Newtonian;
  r.viscosity_Pa_s = viscosity_Pa_s;
  r.maxViscosity_Pa_s = std::max(viscosity_Pa_s, r.maxViscosity_Pa_s);
  return r;
}

Rheology Rheology::powerLaw(double consistency_Pa_sn, double flowIndex, double maxViscosity_Pa_s) {
  Rheology r;
  r.kind = RheologyKind::PowerLaw;
  r.consistency_Pa_sn = consistency_Pa_sn;
  r.flowIndex = flowIndex;
  r.maxViscosity_Pa_s = maxViscosity_Pa_s;
  return r;
}

Rheology Rheology::bingham(double plasticViscosity_Pa_s, double yieldStress_Pa,
                           double regularisation_s) {
  Rheology r;
  r.kind = RheologyKind::Bingham;
  r.viscosity_Pa_s = plasticViscosity_Pa_s;
  r.yieldStress_Pa = yieldStress_Pa;
  r.regularisation_s = regularisation_s;
  r.maxViscosity_Pa_s = plasticViscosity_Pa_s + yieldStress_Pa * regularisation_s;
  return r;
}

Rheology Rheology::herschelBulkley(double consistency_Pa_sn, double flowIndex,
                                   double yieldStress_Pa, double regularisation_s,
                                   double maxViscosity_Pa_s) {
  Rheology r;
  r.kind = RheologyKind::HerschelBulkley;
  r.consistency_Pa_sn = consistency_Pa_sn;
  r.flowIndex = flowIndex;
  r.yieldStress_Pa = yieldStress_Pa;
  r.regularisation_s = regularisation_s;
  r.maxViscosity_Pa_s = maxViscosity_Pa_s;
  return r;
}

}  // namespace annulus::fluid
