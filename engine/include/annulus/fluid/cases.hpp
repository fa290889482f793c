#pragma once
// The fluid module's verification cases, runnable from tests, the slow convergence study and
// the CLI (`annulus fluid-case`). Each returns the computed figure beside its closed form.
#include <string>
#include <utility>
#include <vector>

#include "annulus/fluid/mps_solver.hpp"

namespace annulus::fluid {

// Optional output of a case run: VTU snapshots every `vtuInterval_s` and a wall-load CSV.
struct CaseOutput {
  std::string directory;       // empty: write nothing
  double vtuInterval_s = 0.0;  // 0: only the final state
};

struct HydrostaticCase {
  double depth_m = 0.2, width_m = 0.2, spacing_m = 0.01;
  double endTime_s = 1.5, settleTime_s = 1.0;  // the start-up pressure wave needs ~1 s to die out
  MpsOptions options = defaultFreeSurfaceOptions();
  static MpsOptions defaultFreeSurfaceOptions();
};
struct HydrostaticResult {
  double bottomPressure_Pa = 0;  // time mean after settling, bottom row extrapolated to y = 0
  double effectiveDepth_m = 0;   // mean height of the free-surface (P = 0) particles
  double expectedPressure_Pa =
      0;  // rho g effectiveDepth (for reference: the P = 0 particles sit ~l/2 low)
  double nominalPressure_Pa = 0;  // rho g H, H = fluid area / width = the fill depth
  double relativeError = 0;       // against nominalPressure_Pa
  double noiseStd_Pa = 0;         // frame-to-frame standard deviation after settling
  double noiseRelative = 0;       // noiseStd / (rho g depth)
  int fluidParticles = 0, steps = 0;
};
HydrostaticResult runHydrostaticTank(const HydrostaticCase& c, const CaseOutput& out = {});

struct PoiseuilleCase {
  double height_m = 0.01, spacing_m = 0.0005, density_kg_m3 = 1000.0;
  Rheology rheology = Rheology::newtonian(1.0);
  double pressureGradient_Pa_m = 800.0;  // -dp/dx, applied as a body force
  double endTime_s = 0.15;
  MpsOptions options;
};
struct ProfileResult {
  double l2Error = 0;  // ||u_x - u_exact|| / ||u_exact|| over the fluid particles (the profile)
  double maxVelocity_m_s = 0, expectedMaxVelocity_m_s = 0;
  int fluidParticles = 0, steps = 0;
};
// Newtonian: u = G/(2 mu) y (h - y). Power law: u = n/(n+1) (G/K)^(1/n) (b^(1+1/n) -
// |y-b|^(1+1/n)).
ProfileResult runPlanePoiseuille(const PoiseuilleCase& c, const CaseOutput& out = {});
double poiseuilleExactVelocity_m_s(const PoiseuilleCase& c, double y_m);

struct CouetteCase {
  double innerRadius_m = 0.0355, outerRadius_m = 0.038, spacing_m = 0.0005;
  double omega_rad_s = 10.0, density_kg_m3 = 1000.0, viscosity_Pa_s = 1.8;
  double endTime_s = 0.006, averageFrom_s = 0.0045;
  double eccentricityRatio = 0.0;  // journal bearing when > 0 (inner centre moved along +x)
  int relaxIterations = 200;       // particle packing before an eccentric run
  MpsOptions options;
};
struct CouetteResult {
  double torquePerLength_Nm_m = 0;  // on the inner cylinder, time mean
  double expectedTorquePerLength_Nm_m =
      0;  // 4 pi mu omega Ri^2 Ro^2 / (Ro^2 - Ri^2), sign opposing omega
  double torqueRelativeError = 0;
  double forcePerLength_N_m = 0;          // |F| on the inner cylinder, time mean of the vector
  double expectedForcePerLength_N_m = 0;  // long-bearing full-Sommerfeld load
  double forceRelativeError = 0;
  double attitudeAngle_deg = 0;  // angle between F and the line of centres
  double reynolds = 0;           // omega Ri c / nu
  int fluidParticles = 0, steps = 0;
};
CouetteResult runCouette(const CouetteCase& c, const CaseOutput& out = {});

struct DamBreakCase {
  double columnWidth_m = 0.1, spacing_m = 0.005;  // column a x 2a (Martin & Moyce n^2 = 2)
  double endT = 3.0;                              // in T = t sqrt(2 g / a)
  double maxTimeShiftT = 0.5;  // largest time-origin shift of the experiment fitted
  MpsOptions options = HydrostaticCase::defaultFreeSurfaceOptions();
};
struct SurgePoint {
  double T = 0, computedZ = 0, measuredZ = 0;  // Z = front / a
};
struct DamBreakResult {
  std::vector<SurgePoint> points;  // at the Martin & Moyce sample times up to endT (both columns)
  std::vector<std::pair<double, double>> front;  // (T, Z) after every step
  double maxRelativeError = 0;                   // on the experiment's own clock
  double meanOffset = 0;  // mean (computed - measured) Z: positive means the front leads
  double timeShiftT = 0;  // fitted delay of the experiment's clock (release time), in T
  double maxRelativeErrorShifted = 0;  // with the measured times moved by -timeShiftT
  int fluidParticles = 0, steps = 0;
};
DamBreakResult runDamBreak(const DamBreakCase& c, const CaseOutput& out = {});

// Martin & Moyce (1952), n^2 = 2 column, surge front Z = x/a against T = t sqrt(2g/a).
const std::vector<SurgePoint>& martinMoyceSurge();
// The same figure's smaller column, a = 1.125 in.
const std::vector<SurgePoint>& martinMoyceSurgeSmallColumn();

}  // namespace annulus::fluid
