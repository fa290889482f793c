#pragma once
// 2.5-D annular strip for the coupled solver (strip theory, docs/design.md "Fluid"): a 2-D MPS
// cross-section of the annulus between the pipe (inner wall, moving and spinning) and the hole
// (outer wall, fixed at the origin) that also carries the axial velocity as a field, driven by
// the axial pressure gradient that gives the imposed flow rate.
//
// Use, once per coupling step:
//   strip.setInnerWall({x, y, vx, vy, omega});   // pipe centre offset from the hole centre, etc.
//   strip.advance(dt);                            // sub-steps internally (Courant, viscous limits)
//   StripLoads f = strip.innerWallLoads();        // time mean over that dt, per unit length
//   StripRegime r = strip.regime();               // report with every result (docs/physics.md sec.
//   9)
// The strip has no gravity in its plane: buoyancy belongs to the structure's buoyed weight
// (geometry/derived.hpp), so the loads here are the hydrodynamic part only.
#include <string>

#include "annulus/fluid/mps_solver.hpp"

namespace annulus::fluid {

struct AnnularStripConfig {
  double innerRadius_m = 0.0;  // pipe outer radius R2
  double outerRadius_m = 0.0;  // hole radius R1
  double spacing_m = 0.0;      // at least 4 particles across the concentric gap
  double density_kg_m3 = 1000.0;
  Rheology rheology = Rheology::newtonian(1.0e-3);
  double flowRate_m3_s = 0.0;  // axial flow rate through the annulus
  MpsOptions options = defaultOptions();
  static MpsOptions defaultOptions();
};

struct InnerWallState {
  double offsetX_m = 0.0, offsetY_m = 0.0;  // pipe centre relative to the hole centre
  double velocityX_m_s = 0.0, velocityY_m_s = 0.0;
  double omega_rad_s = 0.0;        // spin, positive counter-clockwise about +z
  double axialVelocity_m_s = 0.0;  // pipe axial speed (tripping), usually 0
};

struct StripLoads {
  double forceX_N_m = 0.0, forceY_N_m = 0.0;  // fluid force on the pipe per unit length
  double torque_Nm_m = 0.0;                   // about the pipe axis, per unit length
  double axialDrag_N_m = 0.0;                 // axial viscous traction per unit length
  double pressureForceX_N_m = 0.0, pressureForceY_N_m = 0.0;  // pressure part of the force
};

struct StripRegime {
  double apparentViscosity_Pa_s = 0.0;  // mean over the fluid particles
  double couetteReynolds = 0.0;         // omega R2 c / nu
  double taylorNumber = 0.0;            // omega^2 R2 c^3 / nu^2
  double axialReynolds = 0.0;           // V (2c) / nu
  bool laminarStripValid = true;        // Ta < 1700 and axial Re < 2100
  std::string note;                     // what is outside validity, if anything
};

struct StripAdvanceReport {
  int substeps = 0;
  double meanPpeIterations = 0.0;
  double maxPpeResidual = 0.0;
  double ppeTimeShare = 0.0;   // PPE time / advance time
  bool offsetLimited = false;  // the requested offset left less than one spacing of film
};

class AnnularStrip {
 public:
  explicit AnnularStrip(const AnnularStripConfig& config);  // InputError on bad configuration

  // Applied at the start of the next advance; during it the centre moves with the velocity.
  // Offsets closer than one particle spacing to the hole wall are limited there (the fluid
  // cannot resolve a thinner film; contact belongs to the structure, docs/physics.md sec. 9).
  void setInnerWall(const InnerWallState& state);
  StripAdvanceReport advance(double dt_s);

  StripLoads innerWallLoads() const { return loads_; }
  StripRegime regime() const;
  double axialPressureGradient_Pa_m() const { return solver_.axialPressureGradient_Pa_m(); }
  double time_s() const { return solver_.time_s(); }
  const MpsSolver& solver() const { return solver_; }

 private:
  AnnularStripConfig config_;
  MpsSolver solver_;
  int inner_ = 0;
  InnerWallState state_;
  bool offsetLimited_ = false;
  StripLoads loads_;
};

}  // namespace annulus::fluid
