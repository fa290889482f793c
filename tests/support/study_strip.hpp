#pragma once
// The study's annulus as a 2.5-D MPS strip (pipe R2 35.5 mm in a 38 mm hole, water density),
// Newtonian at the given kinematic viscosity; shared by the spinning-wall verification and slow
// tests.
#include "annulus/fluid/mps_solver.hpp"
#include "annulus/fluid/particles.hpp"
#include "annulus/fluid/rheology.hpp"
#include "annulus/scenario/fluid_parameters.hpp"

namespace annulus::test {

inline fluid::MpsSolver studyAnnulusStrip(double spacing_m, double kinematicViscosity_m2_s) {
  fluid::AnnulusSpec spec;
  spec.innerRadius_m = 0.0355;
  spec.outerRadius_m = 0.038;
  spec.spacing_m = spacing_m;
  fluid::FluidProperties fp;
  fp.density_kg_m3 = 1000.0;
  RheologySpec rs;
  rs.model = RheologyModel::Newtonian;
  rs.kinematicViscosity_m2_s = kinematicViscosity_m2_s;
  fp.rheology = rheologyFromSpec(rs, fp.density_kg_m3);
  fluid::MpsOptions mo;
  mo.axialField = true;
  return fluid::MpsSolver(fluid::makeAnnulus2d(spec), fp, mo);
}

}  // namespace annulus::test
