#pragma once
// What a 2.5-D strip misses (issue 5, "a 3-D periodic segment mode for checking what strips
// miss"): the same annulus, pipe offset, spin, axial flow and fluid run twice from rest for the
// same simulated time,
//   - as a 2.5-D strip, exactly as the coupled solver's strips run (in-plane MPS, the axial flow
//     carried as a per-particle field, so nothing may vary along the axis), and
//   - as a 3-D segment of the annulus, periodic along the axis, with full 3-D particle motion
//     (Taylor cells, helical and axially varying flow are allowed),
// and their wall loads per unit length are put side by side. Where the flow is z-invariant (below
// the Taylor-vortex onset, Ta ~ 1,700) the two agree to the resolution's error; above it, the
// segment's excess torque and its axial velocity fluctuations are what the strip leaves out.
// The segment's length must hold at least two search radii (7.4 spacings), and a Taylor cell pair
// (about two gaps) for the instability to fit.
#include <functional>
#include <string>

#include "annulus/fluid/mps_solver.hpp"
#include "annulus/fluid/rheology.hpp"

namespace annulus::fluid {

struct SegmentCheckCase {
  double innerRadius_m = 0.005, outerRadius_m = 0.0075, spacing_m = 0.0005;
  double axialLength_m = 0.004;    // the 3-D segment's periodic length
  double eccentricityRatio = 0.0;  // pipe centre moved along +x by this fraction of the gap
  double omega_rad_s = 5.0;        // pipe spin
  double density_kg_m3 = 1000.0;
  Rheology rheology = Rheology::newtonian(1.0);
  double axialFlowRate_m3_s = 0.0;  // imposed along +z through the annulus
  double endTime_s = 0.01, averageFrom_s = 0.0075;
  int relaxIterations = 200;  // particle packing before an eccentric start
  int sectors = 16;           // azimuthal cells of the fluctuation measure
  // Initial random velocity of the fluid particles, this fraction of omega R2 in each component
  // (in-plane only on the strip), drawn from `seed`: the seed of any instability.
  double perturbation = 1e-3;
  unsigned seed = 1;
  // Called now and then with (side 0 strip / 1 segment, simulated time, end time).
  std::function<void(int, double, double)> progress;
};

struct SegmentCheckSide {
  double torque_Nm_m = 0.0;  // fluid on the pipe about its axis, per length, window mean
  double forceX_N_m = 0.0, forceY_N_m = 0.0, force_N_m = 0.0;  // lateral, per length, window mean
  double attitudeAngle_deg = 0.0;           // between the force and the line of centres (+x)
  double axialPressureGradient_Pa_m = 0.0;  // -dp/dz driving the imposed flow, window mean
  // RMS over the fluid particles of the axial velocity minus its mean in the particle's (r, theta)
  // cell, over omega R2, window mean: axial variation (Taylor cells) plus the particles' own noise.
  // The strip's figure (its axial field about the cell mean) is that noise floor.
  double axialFluctuation = 0.0;
  int particles = 0, fluidParticles = 0, steps = 0;
  double wall_s = 0.0;
};

struct SegmentCheckResult {
  SegmentCheckSide strip, segment;
  double expectedTorque_Nm_m =
      0.0;                       // concentric laminar Couette, -4 pi mu w R1^2 R2^2 / (R2^2 - R1^2)
  double couetteReynolds = 0.0;  // omega R c / nu
  double taylorNumber = 0.0;     // omega^2 R c^3 / nu^2 (docs/physics.md sec. 9)
  double torqueDifference = 0.0;  // (segment - strip) / |strip|
  double forceDifference = 0.0;   // (|F| segment - |F| strip) / |F| strip (0 when both vanish)
};

// csvPath: when given, every step of both sides (side, time, torque, force, -dp/dz, fluctuation).
SegmentCheckResult runSegmentCheck(const SegmentCheckCase& c, const std::string& csvPath = "");

}  // namespace annulus::fluid
