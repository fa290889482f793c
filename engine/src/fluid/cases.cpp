#include "annulus/fluid/cases.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "annulus/core/error.hpp"
#include "annulus/io/particle_vtu.hpp"

namespace annulus::fluid {

namespace {
constexpr double kG = 9.80665;
constexpr double kPi = 3.14159265358979323846;

// Writes VTU frames and a wall-load CSV when a directory is given.
class CaseWriter {
 public:
  CaseWriter(const CaseOutput& out, const MpsSolver& solver) : out_(out), solver_(solver) {
    if (out_.directory.empty()) return;
    std::filesystem::create_directories(out_.directory);
    csv_.open(out_.directory + "/wall_loads.csv");
    csv_ << "time_s,wall,Fx_N,Fy_N,Fz_N,Tz_Nm\n";
  }
  void record(bool last) {
    if (out_.directory.empty()) return;
    const double t = solver_.time_s();
    for (std::size_t w = 0; w < solver_.domain().walls.size(); ++w) {
      const WallLoad& l = solver_.wallLoad(static_cast<int>(w));
      const Vec3 f = l.force_N();
      csv_ << t << ',' << solver_.domain().walls[w].name << ',' << f.x() << ',' << f.y() << ','
           << f.z() << ',' << l.torque_Nm.z() << '\n';
    }
    if ((out_.vtuInterval_s > 0.0 && t >= nextVtu_) || last) {
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05d.vtu", frame_++);
      io::writeParticlesVtu(out_.directory + name, solver_.particles(),
                            solver_.referenceNumberDensity());
      nextVtu_ += out_.vtuInterval_s;
    }
  }

 private:
  CaseOutput out_;
  const MpsSolver& solver_;
  std::ofstream csv_;
  double nextVtu_ = 0.0;
  int frame_ = 0;
};

template <class Fn>
int runUntil(MpsSolver& solver, double endTime_s, CaseWriter& writer, Fn&& afterStep) {
  int steps = 0;
  while (solver.time_s() < endTime_s - 1e-12) {
    const double dt = std::min(solver.stableTimeStep_s(), endTime_s - solver.time_s());
    const StepReport r = solver.step(dt);
    ++steps;
    afterStep(r);
    writer.record(solver.time_s() >= endTime_s - 1e-12);
  }
  return steps;
}
}  // namespace

MpsOptions HydrostaticCase::defaultFreeSurfaceOptions() {
  MpsOptions o;
  o.clampNegativePressure = true;
  o.correctedGradient = true;
  return o;
}

HydrostaticResult runHydrostaticTank(const HydrostaticCase& c, const CaseOutput& out) {
  TankSpec spec{c.width_m, c.depth_m * 1.5, c.width_m, c.depth_m, c.spacing_m};
  FluidProperties fluid;
  fluid.density_kg_m3 = 1000.0;
  fluid.rheology = Rheology::newtonian(1.0e-3);
  fluid.gravity_m_s2 = Vec3(0, -kG, 0);
  MpsOptions options = c.options;
  options.maxTimeStep_s =
      std::min(options.maxTimeStep_s, 0.1 * c.spacing_m / std::sqrt(kG * c.depth_m));
  MpsSolver solver(makeTank(spec), fluid, options);
  CaseWriter writer(out, solver);
  const double rho = fluid.density_kg_m3;
  std::vector<double> bottom, surfaceHeight;
  const double l = c.spacing_m;
  HydrostaticResult res;
  res.steps = runUntil(solver, c.endTime_s, writer, [&](const StepReport&) {
    if (solver.time_s() < c.settleTime_s) return;
    const ParticleSet& ps = solver.particles();
    double sum = 0.0, sumY = 0.0, top = 0.0;
    int n = 0, m = 0;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      if (ps.kind[i] != ParticleKind::Fluid) continue;
      if (ps.position_m[i].y() < l) {
        // Bottom row, extrapolated hydrostatically to y = 0.
        sum += ps.pressure_Pa[i] + rho * kG * ps.position_m[i].y();
        ++n;
      }
      if (solver.isSurface(i) && ps.position_m[i].y() > 0.5 * c.depth_m) {
        sumY += ps.position_m[i].y();
        ++m;
      }
      top = std::max(top, ps.position_m[i].y());
    }
    bottom.push_back(n ? sum / n : 0.0);
    surfaceHeight.push_back(m ? sumY / m : top);
  });
  double mean = 0.0, meanH = 0.0;
  for (std::size_t k = 0; k < bottom.size(); ++k) {
    mean += bottom[k];
    meanH += surfaceHeight[k];
  }
  mean /= std::max<std::size_t>(bottom.size(), 1);
  meanH /= std::max<std::size_t>(bottom.size(), 1);
  double var = 0.0;
  for (double p : bottom) var += (p - mean) * (p - mean);
  var /= std::max<std::size_t>(bottom.size(), 1);
  res.bottomPressure_Pa = mean;
  res.effectiveDepth_m = meanH;
  res.expectedPressure_Pa = rho * kG * meanH;
  res.nominalPressure_Pa = rho * kG * c.depth_m;
  res.relativeError = std::abs(mean - res.nominalPressure_Pa) / res.nominalPressure_Pa;
  res.noiseStd_Pa = std::sqrt(var);
  res.noiseRelative = res.noiseStd_Pa / res.nominalPressure_Pa;
  res.fluidParticles = static_cast<int>(solver.particles().count(ParticleKind::Fluid));
  return res;
}

double poiseuilleExactVelocity_m_s(const PoiseuilleCase& c, double y) {
  const double h = c.height_m, g = c.pressureGradient_Pa_m;
  const Rheology& r = c.rheology;
  if (r.kind == RheologyKind::PowerLaw) {
    const double b = 0.5 * h, n = r.flowIndex, e = 1.0 + 1.0 / n;
    const double xi = std::abs(y - b);
    return n / (n + 1.0) * std::pow(g / r.consistency_Pa_sn, 1.0 / n) *
           (std::pow(b, e) - std::pow(std::min(xi, b), e));
  }
  return g / (2.0 * r.viscosity_Pa_s) * y * (h - y);
}

ProfileResult runPlanePoiseuille(const PoiseuilleCase& c, const CaseOutput& out) {
  FluidProperties fluid;
  fluid.density_kg_m3 = c.density_kg_m3;
  fluid.rheology = c.rheology;
  fluid.bodyAcceleration_m_s2 = Vec3(c.pressureGradient_Pa_m / c.density_kg_m3, 0, 0);
  MpsSolver solver(makeChannel(c.height_m, 16.0 * c.spacing_m, c.spacing_m), fluid, c.options);
  CaseWriter writer(out, solver);
  ProfileResult res;
  res.steps = runUntil(solver, c.endTime_s, writer, [](const StepReport&) {});
  const ParticleSet& ps = solver.particles();
  double err = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    const double exact = poiseuilleExactVelocity_m_s(c, ps.position_m[i].y());
    err += std::pow(ps.velocity_m_s[i].x() - exact, 2);
    norm += exact * exact;
    res.maxVelocity_m_s = std::max(res.maxVelocity_m_s, ps.velocity_m_s[i].x());
    ++res.fluidParticles;
  }
  res.l2Error = std::sqrt(err / norm);
  res.expectedMaxVelocity_m_s = poiseuilleExactVelocity_m_s(c, 0.5 * c.height_m);
  return res;
}

CouetteResult runCouette(const CouetteCase& c, const CaseOutput& out) {
  const double gap = c.outerRadius_m - c.innerRadius_m;
  AnnulusSpec spec{c.innerRadius_m, c.outerRadius_m, c.spacing_m,
                   Vec3(c.eccentricityRatio * gap, 0, 0)};
  FluidProperties fluid;
  fluid.density_kg_m3 = c.density_kg_m3;
  fluid.rheology = Rheology::newtonian(c.viscosity_Pa_s);
  MpsSolver solver(makeAnnulus2d(spec), fluid, c.options);
  if (c.eccentricityRatio > 0.0) solver.relaxParticles(c.relaxIterations);
  const int inner = solver.wallIndex("inner");
  solver.setWallMotion(inner, solver.wall(inner).centre_m, Vec3::Zero(), c.omega_rad_s);
  CaseWriter writer(out, solver);
  Vec3 forceSum = Vec3::Zero();
  double torqueSum = 0.0;
  int samples = 0;
  CouetteResult res;
  res.steps = runUntil(solver, c.endTime_s, writer, [&](const StepReport&) {
    if (solver.time_s() < c.averageFrom_s) return;
    const WallLoad& l = solver.wallLoad(inner);
    forceSum += l.force_N();
    torqueSum += l.torque_Nm.z();
    ++samples;
  });
  const double ri = c.innerRadius_m, ro = c.outerRadius_m, mu = c.viscosity_Pa_s, w = c.omega_rad_s;
  res.torquePerLength_Nm_m = torqueSum / std::max(samples, 1);
  // Taylor-Couette, docs/physics.md sec. 7; the fluid resists the spin, hence the sign.
  res.expectedTorquePerLength_Nm_m = -4.0 * kPi * mu * w * ri * ri * ro * ro / (ro * ro - ri * ri);
  res.torqueRelativeError = std::abs(res.torquePerLength_Nm_m - res.expectedTorquePerLength_Nm_m) /
                            std::abs(res.expectedTorquePerLength_Nm_m);
  const Vec3 f = forceSum / std::max(samples, 1);
  res.forcePerLength_N_m = std::hypot(f.x(), f.y());
  const double e = c.eccentricityRatio;
  if (e > 0.0) {
    // Long bearing, full Sommerfeld: W/L = 12 pi mu omega R^3 e / (c^2 (2 + e^2) sqrt(1 - e^2)).
    res.expectedForcePerLength_N_m = 12.0 * kPi * mu * w * ri * ri * ri * e /
                                     (gap * gap * (2.0 + e * e) * std::sqrt(1.0 - e * e));
    res.forceRelativeError = std::abs(res.forcePerLength_N_m - res.expectedForcePerLength_N_m) /
                             res.expectedForcePerLength_N_m;
    // Line of centres is +x (the pipe was moved along +x).
    res.attitudeAngle_deg = std::atan2(std::abs(f.y()), f.x()) * 180.0 / kPi;
  }
  res.reynolds = w * ri * gap * c.density_kg_m3 / mu;
  res.fluidParticles = static_cast<int>(solver.particles().count(ParticleKind::Fluid));
  return res;
}

const std::vector<SurgePoint>& martinMoyceSurge() {
  // Martin & Moyce (1952) Fig. 3, n^2 = 2, a = 2.25 in (digitised, as distributed with PySPH).
  static const std::vector<SurgePoint> data{{0.832, 0.0, 1.217}, {1.219, 0.0, 1.474},
                                            {1.997, 0.0, 2.292}, {2.547, 0.0, 2.995},
                                            {3.345, 0.0, 4.134}, {4.034, 0.0, 4.944}};
  return data;
}

const std::vector<SurgePoint>& martinMoyceSurgeSmallColumn() {
  // Martin & Moyce (1952) Fig. 3, n^2 = 2, a = 1.125 in (same source).
  static const std::vector<SurgePoint> data{{0.849, 0.0, 1.245}, {1.212, 0.0, 1.443},
                                            {1.602, 0.0, 1.884}, {2.283, 0.0, 2.689},
                                            {2.950, 0.0, 3.728}, {3.598, 0.0, 4.528}};
  return data;
}

namespace {
// Front of the computed series at time T (linear between steps; at rest before the first step).
double frontAt(const std::vector<std::pair<double, double>>& series, double restZ, double T) {
  if (series.empty() || T <= series.front().first) {
    if (series.empty() || T <= 0.0) return restZ;
    const double f = T / series.front().first;
    return restZ + f * (series.front().second - restZ);
  }
  auto it = std::lower_bound(series.begin(), series.end(), T,
                             [](const auto& p, double t) { return p.first < t; });
  if (it == series.end()) return series.back().second;
  const auto& [t1, z1] = *it;
  const auto& [t0, z0] = *(it - 1);
  return z0 + (z1 - z0) * (T - t0) / (t1 - t0);
}
}  // namespace

DamBreakResult runDamBreak(const DamBreakCase& c, const CaseOutput& out) {
  const double a = c.columnWidth_m;
  TankSpec spec{5.0 * a, 2.5 * a, a, 2.0 * a, c.spacing_m};
  FluidProperties fluid;
  fluid.density_kg_m3 = 1000.0;
  fluid.rheology = Rheology::newtonian(1.0e-3);
  fluid.gravity_m_s2 = Vec3(0, -kG, 0);
  MpsSolver solver(makeTank(spec), fluid, c.options);
  CaseWriter writer(out, solver);
  const double scale = std::sqrt(2.0 * kG / a);
  DamBreakResult res;
  // Front: the farthest fluid particle on the floor (bottom two rows) that is still part of the
  // body of water (its number density at least half the lattice's, so detached droplets do not
  // count), plus half a spacing; recorded after every step.
  auto front = [&] {
    const ParticleSet& ps = solver.particles();
    double x = 0.0;
    for (std::size_t i = 0; i < ps.size(); ++i)
      if (ps.kind[i] == ParticleKind::Fluid && ps.position_m[i].y() < 2.0 * c.spacing_m &&
          ps.numberDensity[i] >= 0.5 * solver.referenceNumberDensity())
        x = std::max(x, ps.position_m[i].x());
    return (x + 0.5 * c.spacing_m) / a;
  };
  const double restZ = 1.0;
  res.steps = runUntil(solver, c.endT / scale, writer, [&](const StepReport&) {
    res.front.emplace_back(solver.time_s() * scale, front());
  });
  std::vector<SurgePoint> measured;
  for (const auto* table : {&martinMoyceSurge(), &martinMoyceSurgeSmallColumn()})
    for (const SurgePoint& p : *table)
      if (p.T <= c.endT) measured.push_back(p);
  double offset = 0.0;
  for (SurgePoint p : measured) {
    p.computedZ = frontAt(res.front, restZ, p.T);
    res.points.push_back(p);
    res.maxRelativeError =
        std::max(res.maxRelativeError, std::abs(p.computedZ - p.measuredZ) / p.measuredZ);
    offset += p.computedZ - p.measuredZ;
  }
  res.meanOffset = res.points.empty() ? 0.0 : offset / static_cast<double>(res.points.size());
  // The experiment's time origin: the column is released by removing a diaphragm, which takes a
  // finite time, and the measured fronts start late. One shift dT of the measured clock, fitted by
  // least squares on the relative error (grid of 0.001 over [0, maxTimeShiftT]), separates that
  // from the front's motion; the fitted dT is reported and bounded by the caller.
  double bestSum = std::numeric_limits<double>::infinity();
  for (double dT = 0.0; dT <= c.maxTimeShiftT + 1e-12; dT += 0.001) {
    double sum = 0.0;
    for (const SurgePoint& p : res.points) {
      const double e = (frontAt(res.front, restZ, p.T - dT) - p.measuredZ) / p.measuredZ;
      sum += e * e;
    }
    if (sum < bestSum) {
      bestSum = sum;
      res.timeShiftT = dT;
    }
  }
  for (const SurgePoint& p : res.points)
    res.maxRelativeErrorShifted = std::max(
        res.maxRelativeErrorShifted,
        std::abs(frontAt(res.front, restZ, p.T - res.timeShiftT) - p.measuredZ) / p.measuredZ);
  res.fluidParticles = static_cast<int>(solver.particles().count(ParticleKind::Fluid));
  return res;
}

}  // namespace annulus::fluid
