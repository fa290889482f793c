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

}  // namespace annulus::structure
