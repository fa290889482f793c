// Well properties derived from the file: string length, the hole section at a depth, weights.
#include "annulus/well/well.hpp"

#include <algorithm>
#include <cmath>

#include "annulus/core/constants.hpp"
#include "annulus/geometry/derived.hpp"

namespace annulus::well {

double Well::stringLength_m() const {
  double l = 0.0;
  for (const StringComponent& c : stringComponents) l += c.length_m;
  return l;
}

const HoleSection& Well::sectionAt(double md_m) const {
  for (const HoleSection& h : holeSections)
    if (md_m < h.bottomMd_m) return h;
  return holeSections.back();
}

double linearMass_kg_m(const StringComponent& c) {
  if (c.linearMass_kg_m) return *c.linearMass_kg_m;
  const double area_m2 =
      0.25 * kPi * (c.outerDiameter_m * c.outerDiameter_m - c.innerDiameter_m * c.innerDiameter_m);
  return area_m2 * c.materialDensity_kg_m3;
}

double buoyedWeight_N_m(const StringComponent& c, double mudDensity_kg_m3) {
  return linearMass_kg_m(c) * kGravity_m_s2 * (1.0 - mudDensity_kg_m3 / c.materialDensity_kg_m3);
}

double bendingStiffness_Nm2(const StringComponent& c) {
  const double d4 = std::pow(c.outerDiameter_m, 4) - std::pow(c.innerDiameter_m, 4);
  return c.youngsModulus_Pa * kPi * d4 / 64.0;
}

}  // namespace annulus::well
