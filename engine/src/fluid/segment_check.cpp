#include "annulus/fluid/segment_check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "annulus/core/error.hpp"
#include "annulus/fluid/particles.hpp"

namespace annulus::fluid {

namespace {
constexpr double kPi = 3.14159265358979323846;

// RMS of the axial velocity about its mean in (r, theta) cells of the hole-centred polar grid:
// radial cells one spacing wide, `sectors` azimuthal ones. Cells with a single particle carry no
// deviation and are left out (their particle too).
double axialFluctuation_m_s(const MpsSolver& s, bool strip, double outerRadius_m, double spacing_m,
                            int sectors) {
  const ParticleSet& ps = s.particles();
  const int radial = static_cast<int>(std::ceil(outerRadius_m / spacing_m)) + 1;
  const std::size_t cells = static_cast<std::size_t>(radial) * static_cast<std::size_t>(sectors);
  std::vector<double> sum(cells, 0.0), sum2(cells, 0.0);
  std::vector<int> count(cells, 0);
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    const Vec3& x = ps.position_m[i];
    const double r = std::hypot(x.x(), x.y());
    const double a = std::atan2(x.y(), x.x()) + kPi;  // [0, 2 pi]
    const int ir = std::min(radial - 1, static_cast<int>(r / spacing_m));
    const int ia = std::min(sectors - 1, static_cast<int>(a / (2.0 * kPi) * sectors));
    const std::size_t k = static_cast<std::size_t>(ir) * static_cast<std::size_t>(sectors) +
                          static_cast<std::size_t>(ia);
    const double w = strip ? ps.axialVelocity_m_s[i] : ps.velocity_m_s[i].z();
    sum[k] += w;
    sum2[k] += w * w;
    ++count[k];
  }
  double dev = 0.0;
  long long n = 0;
  for (std::size_t k = 0; k < cells; ++k) {
    if (count[k] < 2) continue;
    const double m = sum[k] / count[k];
    dev += std::max(0.0, sum2[k] - count[k] * m * m);
    n += count[k];
  }
  return n > 0 ? std::sqrt(dev / static_cast<double>(n)) : 0.0;
}

// The side's solver: the 2-D strip (with the axial field, as the coupled solver's strips) or the
// 3-D periodic segment, seeded noise added, relaxed when eccentric, the inner wall spinning.
// perLength: what divides the side's loads into loads per unit length.
MpsSolver makeSide(const SegmentCheckCase& c, bool strip, double& perLength) {
  const double gap = c.outerRadius_m - c.innerRadius_m;
  AnnulusSpec spec{c.innerRadius_m, c.outerRadius_m, c.spacing_m,
                   Vec3(c.eccentricityRatio * gap, 0, 0), 0.0};
  FluidProperties fluid;
  fluid.density_kg_m3 = c.density_kg_m3;
  fluid.rheology = c.rheology;
  if (c.axialFlowRate_m3_s != 0.0) fluid.axialFlowRate_m3_s = c.axialFlowRate_m3_s;
  MpsOptions options;
  perLength = 1.0;  // 2-D loads are per unit length already
  Domain domain;
  if (strip) {
    options.axialField = true;  // as the coupled solver's strips
    domain = makeAnnulus2d(spec);
  } else {
    spec.axialLength_m = c.axialLength_m;
    domain = makeAnnulus3d(spec);
    perLength = domain.periodicLength_m.z();
  }
  // Seeded random velocity noise: z-invariant start positions and velocities stay z-invariant in
  // the segment to round-off (no axial velocity grows from nothing), so an instability needs one.
  if (c.perturbation > 0.0) {
    std::mt19937_64 rng(c.seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    const double a = c.perturbation * std::abs(c.omega_rad_s) * c.innerRadius_m;
    ParticleSet& ps = domain.particles;
    for (std::size_t i = 0; i < ps.size(); ++i) {
      const double x = u(rng), y = u(rng), z = u(rng);  // drawn for every particle on both sides
      if (ps.kind[i] == ParticleKind::Fluid) ps.velocity_m_s[i] += a * Vec3(x, y, strip ? 0.0 : z);
    }
  }
  MpsSolver solver(std::move(domain), fluid, options);
  if (c.eccentricityRatio > 0.0) solver.relaxParticles(c.relaxIterations);
  const int inner = solver.wallIndex("inner");
  solver.setWallMotion(inner, solver.wall(inner).centre_m, Vec3::Zero(), c.omega_rad_s);
  return solver;
}

SegmentCheckSide runSide(const SegmentCheckCase& c, bool strip, std::ofstream* csv) {
  const auto t0 = std::chrono::steady_clock::now();
  double perLength = 1.0;
  MpsSolver solver = makeSide(c, strip, perLength);
  const int inner = solver.wallIndex("inner");
  SegmentCheckSide out;
  const double wallSpeed = std::abs(c.omega_rad_s) * c.innerRadius_m;  // the fluctuations' scale
  Vec3 force = Vec3::Zero();
  double torque = 0.0, gradient = 0.0, fluctuation = 0.0;
  int samples = 0;
  double nextReport = 0.0;
  while (solver.time_s() < c.endTime_s - 1e-12) {
    const double dt = std::min(solver.stableTimeStep_s(), c.endTime_s - solver.time_s());
    solver.step(dt);
    ++out.steps;
    if (c.progress && solver.time_s() >= nextReport) {
      c.progress(strip ? 0 : 1, solver.time_s(), c.endTime_s);
      nextReport += c.endTime_s / 20.0;
    }
    const bool window = solver.time_s() >= c.averageFrom_s;
    if (!window && !csv) continue;
    const WallLoad& l = solver.wallLoad(inner);
    const Vec3 f = l.force_N() / perLength;
    const double tz = l.torque_Nm.z() / perLength;
    const double fl = wallSpeed > 0.0 ? axialFluctuation_m_s(solver, strip, c.outerRadius_m,
                                                             c.spacing_m, c.sectors) /
                                            wallSpeed
                                      : 0.0;
    if (csv)
      *csv << (strip ? "strip" : "segment") << ',' << solver.time_s() << ',' << tz << ',' << f.x()
           << ',' << f.y() << ',' << solver.axialPressureGradient_Pa_m() << ',' << fl << '\n';
    if (!window) continue;
    force += f;
    torque += tz;
    gradient += solver.axialPressureGradient_Pa_m();
    fluctuation += fl;
    ++samples;
  }
  const double n = std::max(samples, 1);
  out.forceX_N_m = force.x() / n;
  out.forceY_N_m = force.y() / n;
  out.force_N_m = std::hypot(out.forceX_N_m, out.forceY_N_m);
  out.attitudeAngle_deg = std::atan2(std::abs(out.forceY_N_m), out.forceX_N_m) * 180.0 / kPi;
  out.torque_Nm_m = torque / n;
  out.axialPressureGradient_Pa_m = gradient / n;
  out.axialFluctuation = fluctuation / n;
  out.particles = static_cast<int>(solver.particles().size());
  out.fluidParticles = static_cast<int>(solver.particles().count(ParticleKind::Fluid));
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}
}  // namespace

SegmentCheckResult runSegmentCheck(const SegmentCheckCase& c, const std::string& csvPath) {
  ProblemList p;
  p.requireRange("segment.end_time_s", c.endTime_s, 0.0, 1e3, "s", true);
  p.requireRange("segment.average_from_s", c.averageFrom_s, 0.0, c.endTime_s, "s");
  p.requireRange("segment.eccentricity_ratio", c.eccentricityRatio, 0.0, 1.0, "", false, true);
  if (c.sectors < 1 || c.sectors > 360)
    p.add("segment.sectors",
          "value " + std::to_string(c.sectors) + " out of range; allowed [1, 360]");
  // Two search radii of the 3-D kernel (3.7 l): a shorter period sees a particle's own images.
  p.requireRange("segment.perturbation", c.perturbation, 0.0, 0.1, "");
  p.requireRange("segment.axial_length_m", c.axialLength_m, 7.4 * c.spacing_m, 1.0, "m");
  p.throwIfAny();
  std::ofstream csv;
  if (!csvPath.empty()) {
    csv.open(csvPath);
    if (!csv) throw std::runtime_error("segment check: cannot write " + csvPath);
    csv << "side,time_s,torque_Nm_m,force_x_N_m,force_y_N_m,axial_pressure_gradient_Pa_m,axial_"
           "fluctuation_over_wall_speed\n";
    csv.precision(10);
  }
  SegmentCheckResult r;
  r.strip = runSide(c, true, csv.is_open() ? &csv : nullptr);
  r.segment = runSide(c, false, csv.is_open() ? &csv : nullptr);
  const double ri = c.innerRadius_m, ro = c.outerRadius_m, gap = ro - ri;
  const double mu = c.rheology.apparentViscosity_Pa_s(std::abs(c.omega_rad_s) * ri / gap);
  const double nu = mu / c.density_kg_m3;
  r.expectedTorque_Nm_m = -4.0 * kPi * mu * c.omega_rad_s * ri * ri * ro * ro / (ro * ro - ri * ri);
  r.couetteReynolds = std::abs(c.omega_rad_s) * ri * gap / nu;
  r.taylorNumber = c.omega_rad_s * c.omega_rad_s * ri * gap * gap * gap / (nu * nu);
  r.torqueDifference = r.strip.torque_Nm_m != 0.0 ? (r.segment.torque_Nm_m - r.strip.torque_Nm_m) /
                                                        std::abs(r.strip.torque_Nm_m)
                                                  : 0.0;
  r.forceDifference =
      r.strip.force_N_m > 0.0 ? (r.segment.force_N_m - r.strip.force_N_m) / r.strip.force_N_m : 0.0;
  return r;
}

}  // namespace annulus::fluid
