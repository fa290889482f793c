#include "annulus/fluid/annular_strip.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "annulus/core/error.hpp"

namespace annulus::fluid {

namespace {
constexpr double kPi = 3.14159265358979323846;

MpsSolver makeStripSolver(const AnnularStripConfig& c) {
  ProblemList p;
  p.requireRange("strip.flowRate_m3_s", c.flowRate_m3_s, -1.0, 1.0, "m3/s");
  p.requireRange("strip.density_kg_m3", c.density_kg_m3, 0.0,
                 std::numeric_limits<double>::infinity(), "kg/m3", true);
  p.throwIfAny();
  c.rheology.validate("strip.rheology");
  FluidProperties fluid;
  fluid.density_kg_m3 = c.density_kg_m3;
  fluid.rheology = c.rheology;
  fluid.axialFlowRate_m3_s = c.flowRate_m3_s;
  MpsOptions options = c.options;
  options.axialField = true;
  return MpsSolver(makeAnnulus2d({c.innerRadius_m, c.outerRadius_m, c.spacing_m}), fluid, options);
}
}  // namespace

MpsOptions AnnularStripConfig::defaultOptions() {
  MpsOptions o;
  o.axialField = true;
  return o;
}

AnnularStrip::AnnularStrip(const AnnularStripConfig& config)
    : config_(config), solver_(makeStripSolver(config)) {
  inner_ = solver_.wallIndex("inner");
}

void AnnularStrip::setInnerWall(const InnerWallState& s) {
  ProblemList p;
  p.requireFinite("strip.inner.offsetX_m", s.offsetX_m);
  p.requireFinite("strip.inner.offsetY_m", s.offsetY_m);
  p.requireFinite("strip.inner.velocityX_m_s", s.velocityX_m_s);
  p.requireFinite("strip.inner.velocityY_m_s", s.velocityY_m_s);
  p.requireFinite("strip.inner.omega_rad_s", s.omega_rad_s);
  p.requireFinite("strip.inner.axialVelocity_m_s", s.axialVelocity_m_s);
  p.throwIfAny();
  state_ = s;
  const double gap = config_.outerRadius_m - config_.innerRadius_m;
  const double limit = gap - config_.spacing_m;
  const double e = std::hypot(s.offsetX_m, s.offsetY_m);
  Vec3 centre(s.offsetX_m, s.offsetY_m, 0.0);
  offsetLimited_ = e > limit;
  if (offsetLimited_) centre *= limit / e;
  solver_.setWallMotion(inner_, centre, Vec3(s.velocityX_m_s, s.velocityY_m_s, 0.0), s.omega_rad_s,
                        s.axialVelocity_m_s);
}

StripAdvanceReport AnnularStrip::advance(double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    throw InputError("strip.dt_s", "must be positive and finite");
  StripAdvanceReport rep;
  rep.offsetLimited = offsetLimited_;
  double elapsed = 0.0, ppeTime = 0.0, stepTime = 0.0, iterations = 0.0;
  StripLoads sum;
  const double gap = config_.outerRadius_m - config_.innerRadius_m;
  while (elapsed < dt_s * (1.0 - 1e-12)) {
    const double h = std::min(solver_.stableTimeStep_s(), dt_s - elapsed);
    // The pipe centre moves during the step; keep it a spacing away from the hole wall.
    const Vec3 c = solver_.wall(inner_).centre_m;
    if (c.norm() > gap - config_.spacing_m) {
      solver_.setWallMotion(inner_, c * ((gap - config_.spacing_m) / c.norm()), Vec3::Zero(),
                            state_.omega_rad_s, state_.axialVelocity_m_s);
      rep.offsetLimited = true;
    }
    const StepReport r = solver_.step(h);
    const WallLoad& l = solver_.wallLoad(inner_);
    sum.forceX_N_m += h * l.force_N().x();
    sum.forceY_N_m += h * l.force_N().y();
    sum.torque_Nm_m += h * l.torque_Nm.z();
    sum.axialDrag_N_m += h * l.viscousForce_N.z();
    sum.pressureForceX_N_m += h * l.pressureForce_N.x();
    sum.pressureForceY_N_m += h * l.pressureForce_N.y();
    elapsed += h;
    ppeTime += r.ppeTime_s;
    stepTime += r.stepTime_s;
    iterations += r.ppeIterations;
    rep.maxPpeResidual = std::max(rep.maxPpeResidual, r.ppeRelativeResidual);
    ++rep.substeps;
  }
  loads_.forceX_N_m = sum.forceX_N_m / elapsed;
  loads_.forceY_N_m = sum.forceY_N_m / elapsed;
  loads_.torque_Nm_m = sum.torque_Nm_m / elapsed;
  loads_.axialDrag_N_m = sum.axialDrag_N_m / elapsed;
  loads_.pressureForceX_N_m = sum.pressureForceX_N_m / elapsed;
  loads_.pressureForceY_N_m = sum.pressureForceY_N_m / elapsed;
  rep.meanPpeIterations = iterations / rep.substeps;
  rep.ppeTimeShare = stepTime > 0.0 ? ppeTime / stepTime : 0.0;
  return rep;
}

StripRegime AnnularStrip::regime() const {
  StripRegime r;
  const double c = config_.outerRadius_m - config_.innerRadius_m;
  const double r2 = config_.innerRadius_m;
  r.apparentViscosity_Pa_s = solver_.meanFluidViscosity_Pa_s();
  const double nu = r.apparentViscosity_Pa_s / config_.density_kg_m3;
  const double omega = std::abs(state_.omega_rad_s);
  r.couetteReynolds = omega * r2 * c / nu;
  r.taylorNumber = omega * omega * r2 * c * c * c / (nu * nu);
  const double area = kPi * (config_.outerRadius_m * config_.outerRadius_m - r2 * r2);
  r.axialReynolds = std::abs(config_.flowRate_m3_s) / area * 2.0 * c / nu;
  // Taylor-vortex onset Ta ~ 1700 and pipe-flow transition Re ~ 2100 (docs/physics.md sec. 9).
  if (r.taylorNumber >= 1700.0)
    r.note +=
        "Taylor number above 1700: Taylor vortices, a laminar 2-D strip is outside its validity. ";
  if (r.axialReynolds >= 2100.0)
    r.note += "axial Reynolds number above 2100: transitional/turbulent axial flow. ";
  r.laminarStripValid = r.note.empty();
  return r;
}

}  // namespace annulus::fluid
