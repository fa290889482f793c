#include "annulus/fluid/mps_solver.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <type_traits>

#include "annulus/core/error.hpp"
#include "fluid/parallel_rows.hpp"
#include "fluid/ppe.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace annulus::fluid {

namespace {

// A squared distance above this is surely beyond radius re: sqrt(d2) > re even after rounding, so
// a loop may skip the pair before taking the root, and the pairs it keeps are the ones it kept
// when it took the root of every pair (the same arithmetic, bit for bit).
inline double surelyBeyond2(double re_m) { return re_m * re_m * (1.0 + 1e-9); }

using Clock = std::chrono::steady_clock;
double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
constexpr double kInf = std::numeric_limits<double>::infinity();

void mergeLoads(std::vector<WallLoad>& into, const std::vector<WallLoad>& from) {
  for (std::size_t w = 0; w < into.size(); ++w) {
    into[w].pressureForce_N += from[w].pressureForce_N;
    into[w].viscousForce_N += from[w].viscousForce_N;
    into[w].guardForce_N += from[w].guardForce_N;
    into[w].torque_Nm += from[w].torque_Nm;
  }
}
}  // namespace

template <class Body>
void MpsSolver::LoadTerms::gather(int particles, Body&& body) {
  count_ = (particles + detail::kParticleChunk - 1) / detail::kParticleChunk;
  if (static_cast<int>(chunks_.size()) < count_) chunks_.resize(static_cast<std::size_t>(count_));
#pragma omp parallel for schedule(static, 1)
  for (int c = 0; c < count_; ++c) {
    std::vector<LoadTerm>& terms = chunks_[static_cast<std::size_t>(c)].value;
    terms.clear();
    for (int i = c * detail::kParticleChunk, end = std::min(particles, i + detail::kParticleChunk);
         i < end; ++i)
      body(i, terms);
  }
}

void MpsSolver::LoadTerms::sumInto(std::vector<WallLoad>& loads) const {
  for (int c = 0; c < count_; ++c)
    for (const LoadTerm& t : chunks_[static_cast<std::size_t>(c)].value) {
      WallLoad& l = loads[static_cast<std::size_t>(t.wall)];
      (t.kind == LoadTerm::Viscous ? l.viscousForce_N
       : t.kind == LoadTerm::Guard ? l.guardForce_N
                                   : l.pressureForce_N) += t.force_N;
      l.torque_Nm += t.torque_Nm;
    }
}

LatticeConstants latticeConstants(int dimension, double spacing_m, double re_m) {
  const int reach = static_cast<int>(std::ceil(re_m / spacing_m)) + 1;
  double sumW = 0.0, sumR2W = 0.0;
  const int kz = dimension == 3 ? reach : 0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -kz; k <= kz; ++k) {
        if (i == 0 && j == 0 && k == 0) continue;
        const double r = spacing_m * std::sqrt(double(i * i + j * j + k * k));
        const double w = mpsWeight(r, re_m);
        sumW += w;
        sumR2W += r * r * w;
      }
  return {sumW, sumW > 0.0 ? sumR2W / sumW : 0.0};
}

int latticeNeighbourCount(int dimension, double reOverSpacing) {
  const int reach = static_cast<int>(std::ceil(reOverSpacing));
  int count = 0;
  const int kz = dimension == 3 ? reach : 0;
  for (int i = -reach; i <= reach; ++i)
    for (int j = -reach; j <= reach; ++j)
      for (int k = -kz; k <= kz; ++k)
        if ((i || j || k) && std::sqrt(double(i * i + j * j + k * k)) < reOverSpacing) ++count;
  return count;
}

MpsSolver::MpsSolver(Domain domain, FluidProperties fluid, MpsOptions options)
    : fluid_(std::move(fluid)), options_(options) {
  s_.domain = std::move(domain);
  ProblemList p;
  p.requireRange("fluid.density_kg_m3", fluid_.density_kg_m3, 0.0, kInf, "kg/m3", true);
  p.requireRange("fluid.spacing_m", s_.domain.spacing_m, 0.0, kInf, "m", true);
  p.requireRange("fluid.smallRadiusFactor", options_.smallRadiusFactor, 1.5, 4.5, "");
  p.requireRange("fluid.largeRadiusFactor", options_.largeRadiusFactor, options_.smallRadiusFactor,
                 4.5, "");
  p.requireRange("fluid.courantNumber", options_.courantNumber, 0.0, 1.0, "", true);
  p.requireRange("fluid.viscousSafety", options_.viscousSafety, 0.0, 1.0, "", true);
  p.requireRange("fluid.mixedSourceGamma", options_.mixedSourceGamma, 0.0, 1.0, "");
  p.requireRange("fluid.ppeOrderingReuse", options_.ppeOrderingReuse, 0, 1000000, "");
  if (s_.domain.dimension != 2 && s_.domain.dimension != 3)
    p.add("fluid.dimension", "must be 2 or 3");
  if (s_.domain.particles.count(ParticleKind::Fluid) == 0)
    p.add("fluid.particles", "no fluid particles");
  if (fluid_.axialFlowRate_m3_s && s_.domain.flowArea_m2 <= 0.0)
    p.add("fluid.axialFlowRate_m3_s", "the domain has no axial flow area");
  p.throwIfAny();
  fluid_.rheology.validate("fluid.rheology");

  const double l = s_.domain.spacing_m;
  const int d = s_.domain.dimension;
  reSmall_m_ = options_.smallRadiusFactor * l;
  reLarge_m_ = options_.largeRadiusFactor * l;
  const LatticeConstants small = latticeConstants(d, l, reSmall_m_);
  const LatticeConstants large = latticeConstants(d, l, reLarge_m_);
  n0Small_ = small.numberDensity;
  neighbourCount0_ = latticeNeighbourCount(d, reSmall_m_ / l);
  lambdaSmall_m2_ = small.lambda_m2;
  n0Large_ = large.numberDensity;
  lambdaLarge_m2_ = large.lambda_m2;
  particleMass_kg_ = fluid_.density_kg_m3 * std::pow(l, d);
  box_.periodic = s_.domain.periodic;
  box_.origin_m = s_.domain.periodicOrigin_m;
  box_.length_m = s_.domain.periodicLength_m;
  const std::size_t n = s_.domain.particles.size();
  s_.predicted_m_s.assign(n, Vec3::Zero());
  s_.surface.assign(n, 0);
  s_.loads.assign(s_.domain.walls.size(), WallLoad{});
  ppe_ = std::make_unique<PressureSolver>();
  ppe_->setOrderingReuse(options_.ppeOrderingReuse);
  ppe_->setFactorReuse(options_.ppeFactorReuseIterations, options_.ppeFactorRefreshIterations,
                       options_.ppeFactorReuseTolerance);
  ppe_->setFactorisation(options_.ppeFactorisation == PpeFactorisation::Simplicial
                             ? PressureSolver::Factorisation::Simplicial
                         : options_.ppeFactorisation == PpeFactorisation::Supernodal
                             ? PressureSolver::Factorisation::Supernodal
                             : PressureSolver::Factorisation::Auto);
  ParticleSet& ps = s_.domain.particles;
  for (std::size_t i = 0; i < n; ++i)
    ps.viscosity_Pa_s[i] = fluid_.rheology.apparentViscosity_Pa_s(0.0);
  updateWallParticles();
}

MpsSolver::~MpsSolver() = default;
MpsSolver::MpsSolver(MpsSolver&&) noexcept = default;
MpsSolver& MpsSolver::operator=(MpsSolver&&) noexcept = default;

void MpsSolver::setState(const State& state) {
  if (state.domain.particles.size() != s_.domain.particles.size() ||
      state.domain.walls.size() != s_.domain.walls.size())
    throw std::invalid_argument("MpsSolver::setState: a state of another domain");
  s_ = state;
  atSetState_ = true;
}

void MpsSolver::setWallMotion(int wall, const Vec3& centre_m, const Vec3& velocity_m_s,
                              double omega_rad_s, double axialVelocity_m_s) {
  Wall& w = s_.domain.walls.at(static_cast<std::size_t>(wall));
  w.centre_m = centre_m;
  w.velocity_m_s = velocity_m_s;
  w.omega_rad_s = omega_rad_s;
  w.axialVelocity_m_s = axialVelocity_m_s;
  // A 3-D segment carries the axial motion in the z velocity itself.
  if (s_.domain.dimension == 3) w.velocity_m_s.z() = axialVelocity_m_s;
  updateWallParticles();
  s_.stableStepCache_s = -1.0;
}

void MpsSolver::updateWallParticles() {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] == ParticleKind::Fluid) continue;
    const Wall& w = s_.domain.walls[ps.wall[i]];
    Vec3 x = w.centre_m + ps.wallOffset_m[i];
    box_.wrap(x);
    ps.position_m[i] = x;
    ps.velocity_m_s[i] = w.rigidVelocity_m_s(x);
    ps.axialVelocity_m_s[i] = w.axialVelocity_m_s;
    s_.predicted_m_s[i] = ps.velocity_m_s[i];
  }
}

double MpsSolver::stableTimeStep_s() const {
  // Cached: the callers' step loops and step() itself (for the density term) ask for it with the
  // state unchanged; step(), setWallMotion() and relaxParticles() invalidate it.
  if (s_.stableStepCache_s > 0.0) return s_.stableStepCache_s;
  const ParticleSet& ps = s_.domain.particles;
  double speed = 0.0, nuMax = 0.0;
  const int n = static_cast<int>(ps.size());
#pragma omp parallel for schedule(static, detail::kParticleChunk) reduction(max : speed, nuMax)
  for (int i = 0; i < n; ++i) {
    speed = std::max(speed, ps.velocity_m_s[i].norm());
    if (ps.kind[i] == ParticleKind::Fluid)
      nuMax = std::max(nuMax, ps.viscosity_Pa_s[i] / fluid_.density_kg_m3);
  }
  const double l = s_.domain.spacing_m;
  double dt = options_.maxTimeStep_s;
  if (speed > 0.0) dt = std::min(dt, options_.courantNumber * l / speed);
  // Explicit diffusion: the Laplacian update is a positive average for dt < lambda / (2 d nu).
  if (nuMax > 0.0)
    dt = std::min(dt,
                  options_.viscousSafety * lambdaLarge_m2_ / (2.0 * s_.domain.dimension * nuMax));
  const double g = (fluid_.gravity_m_s2 + fluid_.bodyAcceleration_m_s2).norm();
  if (g > 0.0) dt = std::min(dt, options_.courantNumber * std::sqrt(l / g));
  s_.stableStepCache_s = dt;
  return dt;
}

Vec3 MpsSolver::ghostVelocity(std::size_t i, std::size_t j, double& ratio,
                              bool cachedGeometry) const {
  const ParticleSet& ps = s_.domain.particles;
  const Wall& w = s_.domain.walls[ps.wall[j]];
  if (!options_.noSlipMirror) {
    ratio = -1.0;
    return ps.velocity_m_s[j];
  }
  // Mirror no-slip (Morris et al. 1997): extrapolate linearly from fluid particle i through the
  // wall surface, u_j = u_s + (d_j / d_i)(u_s - u_i), u_s the wall velocity at the surface.
  double distanceI = 0.0, depthJ = 0.0;
  Vec3 normalI;
  if (cachedGeometry) {
    const std::size_t at = i * s_.domain.walls.size() + static_cast<std::size_t>(ps.wall[j]);
    const GeometryScan& g = scan();
    distanceI = g.fluidWallDistance_m[at];
    depthJ = g.wallDepth_m[j];
    normalI = g.fluidWallNormal[at];
  } else {
    distanceI = w.surface.signedDistance_m(ps.position_m[i], w.centre_m);
    depthJ = -w.surface.signedDistance_m(ps.position_m[j], w.centre_m);
    normalI = w.surface.fluidNormal(ps.position_m[i], w.centre_m);
  }
  const double l = s_.domain.spacing_m;
  const double di = std::max(distanceI, 0.1 * l);
  const double dj = std::max(depthJ, 0.0);
  ratio = std::min(dj / di, options_.mirrorRatioMax);
  const Vec3 xs = ps.position_m[i] - di * normalI;
  const Vec3 us = w.rigidVelocity_m_s(xs);
  return us + ratio * (us - ps.velocity_m_s[i]);
}

// About a third (re_small) to two thirds (re_large) of a row's Verlet candidates are within the
// radius, in no order a branch could predict: a mispredicted branch per candidate, then a root
// and a division that waited on it, made the small-pair scan a sizeable share of a two-way run
// (docs/performance-history.md). So each candidate is written to the next slot unconditionally and
// the slot kept only when within the cut, without a branch; the callers take the roots of the kept
// ones in a second pass. The same pairs in the same order as one branching loop: the same sums, bit
// for bit.
std::size_t MpsSolver::gatherWithin(int i, double cut2, Pair* out) const {
  const ParticleSet& ps = s_.domain.particles;
  const auto& off = s_.neighbours.offsets();
  const auto& nb = s_.neighbours.indices();
  const Vec3 xi = ps.position_m[i];
  std::size_t kept = 0;
  if (!box_.anyPeriodic()) {
    // No periodic axis (every annulus strip): the displacement is xj - xi, as
    // PeriodicBox::displacement returns it then, without its per-axis loop, which kept the
    // vector on the stack (docs/performance-history.md). The same numbers bit for bit.
    for (int s = off[i]; s < off[i + 1]; ++s) {
      const int j = nb[s];
      Pair& o = out[kept];  // fields written in place, not through a temporary on the stack
      o.r_m = ps.position_m[j] - xi;
      const double d2 = o.r_m.squaredNorm();
      o.w = d2;
      o.j = j;
      kept += d2 <= cut2 ? 1 : 0;
    }
    return kept;
  }
  for (int s = off[i]; s < off[i + 1]; ++s) {
    const int j = nb[s];
    const Vec3 r = box_.displacement(xi, ps.position_m[j]);
    const double d2 = r.squaredNorm();
    out[kept] = Pair{r, d2, j};
    kept += d2 <= cut2 ? 1 : 0;
  }
  return kept;
}

namespace {
// Per-thread room for one row's candidates (gatherWithin), kept between rows and steps.
template <class T>
T* rowScratch(std::size_t size) {
  thread_local std::vector<T> scratch;
  if (scratch.size() < size) scratch.resize(size);
  return scratch.data();
}
}  // namespace

double MpsSolver::shearRate_1_s(int i) const {
  const ParticleSet& ps = s_.domain.particles;
  const int d = s_.domain.dimension;
  const auto& off = s_.neighbours.offsets();
  Eigen::Matrix3d grad = Eigen::Matrix3d::Zero();
  Vec3 gradW = Vec3::Zero();
  Pair* near = rowScratch<Pair>(static_cast<std::size_t>(off[i + 1] - off[i]));
  const std::size_t kept = gatherWithin(i, surelyBeyond2(reSmall_m_), near);
  for (std::size_t q = 0; q < kept; ++q) {
    const int j = near[q].j;
    const Vec3& r = near[q].r_m;
    const double dist = std::sqrt(near[q].w);
    const double w = mpsWeight(dist, reSmall_m_);
    if (w <= 0.0) continue;
    Vec3 uj = ps.velocity_m_s[j];
    double wj = ps.axialVelocity_m_s[j];
    if (ps.kind[j] != ParticleKind::Fluid) {
      double ratio = 0.0;
      uj = ghostVelocity(static_cast<std::size_t>(i), static_cast<std::size_t>(j), ratio);
      if (ratio >= 0.0)
        wj = ps.axialVelocity_m_s[j] + ratio * (ps.axialVelocity_m_s[j] - ps.axialVelocity_m_s[i]);
    }
    const double f = w / (dist * dist);
    grad += f * (uj - ps.velocity_m_s[i]) * r.transpose();
    gradW += f * (wj - ps.axialVelocity_m_s[i]) * r;
  }
  grad *= d / n0Small_;
  gradW *= d / n0Small_;
  const Eigen::Matrix3d strain = 0.5 * (grad + grad.transpose());
  return std::sqrt(2.0 * strain.squaredNorm() + gradW.squaredNorm());
}

void MpsSolver::computeViscosity() {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  if (fluid_.rheology.kind == RheologyKind::Newtonian) {
    std::fill(ps.viscosity_Pa_s.begin(), ps.viscosity_Pa_s.end(), fluid_.rheology.viscosity_Pa_s);
    return;
  }
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    ps.viscosity_Pa_s[i] = fluid_.rheology.apparentViscosity_Pa_s(shearRate_1_s(i));
  }
}

double MpsSolver::kineticEnergy_J() const {
  const ParticleSet& ps = s_.domain.particles;
  double e = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == ParticleKind::Fluid)
      e += 0.5 * particleMass_kg_ *
           (ps.velocity_m_s[i].squaredNorm() + ps.axialVelocity_m_s[i] * ps.axialVelocity_m_s[i]);
  return e;
}

double MpsSolver::viscousDissipationRate_W() const {
  const ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  if (s_.neighbours.offsets().size() != ps.size() + 1) return 0.0;  // before the first step
  const double volume = particleMass_kg_ / fluid_.density_kg_m3;
  std::vector<double> rate(static_cast<std::size_t>(n), 0.0);
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    const double g = shearRate_1_s(i);
    rate[static_cast<std::size_t>(i)] = ps.viscosity_Pa_s[i] * g * g * volume;
  }
  double sum = 0.0;  // in particle order: the same for any thread count
  for (const double r : rate) sum += r;
  return sum;
}

void MpsSolver::cacheWallGeometry(GeometryScan& g) {
  const ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const std::size_t walls = s_.domain.walls.size();
  g.wallDepth_m.assign(static_cast<std::size_t>(n), 0.0);
  g.wallNormal.assign(static_cast<std::size_t>(n), Vec3::Zero());
  g.fluidWallDistance_m.assign(static_cast<std::size_t>(n) * walls, 0.0);
  g.fluidWallNormal.assign(static_cast<std::size_t>(n) * walls, Vec3::Zero());
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    if (ps.kind[i] != ParticleKind::Fluid) {
      if (ps.wall[k] < 0) continue;
      const Wall& w = s_.domain.walls[ps.wall[k]];
      g.wallDepth_m[k] = -w.surface.signedDistance_m(ps.position_m[k], w.centre_m);
      g.wallNormal[k] = w.surface.fluidNormal(ps.position_m[k], w.centre_m);
      continue;
    }
    for (std::size_t m = 0; m < walls; ++m) {
      const Wall& w = s_.domain.walls[m];
      g.fluidWallDistance_m[k * walls + m] =
          w.surface.signedDistance_m(ps.position_m[k], w.centre_m);
      g.fluidWallNormal[k * walls + m] = w.surface.fluidNormal(ps.position_m[k], w.centre_m);
    }
  }
}

bool MpsSolver::scanCurrent(const GeometryScan& g) const {
  const ParticleSet& ps = s_.domain.particles;
  if (g.keyList == 0 || g.keyList != s_.neighbours.serial() ||
      g.keyPositions_m.size() != ps.position_m.size() ||
      g.keyCentres_m.size() != s_.domain.walls.size() ||
      g.viscousKept.size() != ps.position_m.size())
    return false;
  for (std::size_t m = 0; m < s_.domain.walls.size(); ++m)
    if (std::memcmp(g.keyCentres_m[m].data(), s_.domain.walls[m].centre_m.data(), sizeof(Vec3)) !=
        0)
      return false;
  return std::memcmp(g.keyPositions_m.data(), ps.position_m.data(),
                     ps.position_m.size() * sizeof(Vec3)) == 0;
}

void MpsSolver::keepScanKey(GeometryScan& g) {
  g.keyList = s_.neighbours.serial();
  g.keyPositions_m = s_.domain.particles.position_m;
  g.keyCentres_m.resize(s_.domain.walls.size());
  for (std::size_t m = 0; m < s_.domain.walls.size(); ++m)
    g.keyCentres_m[m] = s_.domain.walls[m].centre_m;
}

void MpsSolver::predictVelocity(double dt) {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const int d = s_.domain.dimension;
  const double rho = fluid_.density_kg_m3;
  const double kLap = 2.0 * d / (lambdaLarge_m2_ * n0Large_);  // docs/physics.md sec. 4 Laplacian
  const Vec3 accel = fluid_.gravity_m_s2 + fluid_.bodyAcceleration_m_s2;
  const auto& off = s_.neighbours.offsets();
  const bool axial = options_.axialField;
  const double mass = particleMass_kg_;
  const double cut2 = surelyBeyond2(reLarge_m_);
  // The wall's terms are recorded per chunk of particles and summed in particle order after the
  // loop: the same sums bit for bit on any number of threads.
  // The axial increments are applied after the loop: every particle's Laplacian reads the
  // velocities at the start of the step (updated in place, a neighbour's read the new or the old
  // value depending on which thread got there first).
  if (axial) axialIncrement_m_s_.assign(static_cast<std::size_t>(n), 0.0);
  // The pairs and the wall geometry of this state, unless an earlier step scanned the same state
  // (GeometryScan): the first step after setState() keeps its scan in the start slot.
  bool scan = false;
  if (scanCurrent(scans_[kStartScan]))
    activeScan_ = kStartScan;
  else if (scanCurrent(scans_[kStepScan]))
    activeScan_ = kStepScan;
  else {
    scan = true;
    activeScan_ = atSetState_ ? kStartScan : kStepScan;
  }
  if (atSetState_) {
    // A repeat of the step the last setState() started from, or a new start state.
    // (the clock too: a state at rest repeats its positions from one coupling step to the next)
    startRepeated_ = !scan && activeScan_ == kStartScan && s_.time_s == iterationStart_s_;
    if (!startRepeated_) iterationPressure_Pa_.clear();
    iterationStart_s_ = s_.time_s;
  }
  GeometryScan& g = scans_[activeScan_];
  if (scan) {
    ++geometryScans_;
    g.keyList = 0;  // until the scan below is complete
    cacheWallGeometry(g);
    g.viscousJ.resize(s_.neighbours.indices().size());
    g.viscousW.resize(s_.neighbours.indices().size());
    g.viscousKept.assign(static_cast<std::size_t>(n), 0);
  }
  loadTerms_.gather(n, [&](int i, std::vector<LoadTerm>& terms) {
    if (ps.kind[i] != ParticleKind::Fluid) return;
    Vec3 lap = Vec3::Zero();
    double lapW = 0.0;
    const double mui = ps.viscosity_Pa_s[i];
    // The harmonic mean below for a neighbour of the same viscosity (every pair of a Newtonian
    // fluid): the same expression, evaluated once.
    const double nuSame = 2.0 * mui * mui / (mui + mui) / rho;
    const std::size_t row = static_cast<std::size_t>(off[i]);
    int* const rowJ = g.viscousJ.data() + row;
    double* const rowW = g.viscousW.data() + row;
    if (scan) {
      Pair* near = rowScratch<Pair>(static_cast<std::size_t>(off[i + 1] - off[i]));
      const std::size_t found = gatherWithin(i, cut2, near);
      for (std::size_t q = 0; q < found; ++q) {
        rowJ[q] = near[q].j;
        rowW[q] = mpsWeight(std::sqrt(near[q].w), reLarge_m_);
      }
      g.viscousKept[static_cast<std::size_t>(i)] = static_cast<int>(found);
    }
    const std::size_t kept = static_cast<std::size_t>(g.viscousKept[static_cast<std::size_t>(i)]);
    for (std::size_t q = 0; q < kept; ++q) {
      const int j = rowJ[q];
      const double w = rowW[q];
      if (w <= 0.0) continue;
      if (ps.kind[j] == ParticleKind::Fluid) {
        const double muj = ps.viscosity_Pa_s[j];
        // Harmonic mean keeps the flux continuous across a viscosity jump.
        const double nu = muj == mui ? nuSame : 2.0 * mui * muj / (mui + muj) / rho;
        lap += nu * w * (ps.velocity_m_s[j] - ps.velocity_m_s[i]);
        if (axial) lapW += nu * w * (ps.axialVelocity_m_s[j] - ps.axialVelocity_m_s[i]);
        continue;
      }
      double ratio = 0.0;
      const Vec3 ghost =
          ghostVelocity(static_cast<std::size_t>(i), static_cast<std::size_t>(j), ratio, true);
      const double nu = mui / rho;
      Vec3 term = nu * w * (ghost - ps.velocity_m_s[i]);
      if (axial) {
        const double ws = ps.axialVelocity_m_s[j];
        const double wGhost = ratio >= 0.0 ? ws + ratio * (ws - ps.axialVelocity_m_s[i]) : ws;
        const double termW = nu * w * (wGhost - ps.axialVelocity_m_s[i]);
        lapW += termW;
        term.z() += termW;  // axial traction on the wall, carried in the z component
      }
      if (!axial)
        lap += term;
      else
        lap += Vec3(term.x(), term.y(), 0.0);
      // The wall takes the opposite of the momentum it gives fluid particle i.
      const Wall& wall = s_.domain.walls[ps.wall[j]];
      const Vec3 force = -mass * kLap * term;
      const Vec3 xs = ps.position_m[j] + g.wallDepth_m[static_cast<std::size_t>(j)] *
                                             g.wallNormal[static_cast<std::size_t>(j)];
      terms.push_back(
          LoadTerm{ps.wall[j], LoadTerm::Viscous, force, (xs - wall.centre_m).cross(force)});
    }
    s_.predicted_m_s[i] = ps.velocity_m_s[i] + dt * (kLap * lap + accel);
    if (axial) axialIncrement_m_s_[static_cast<std::size_t>(i)] = dt * kLap * lapW;
  });
  if (scan) keepScanKey(g);
  if (axial)
    for (int i = 0; i < n; ++i)
      ps.axialVelocity_m_s[i] += axialIncrement_m_s_[static_cast<std::size_t>(i)];
  std::vector<WallLoad> local(s_.loads.size());
  loadTerms_.sumInto(local);
  mergeLoads(s_.loads, local);
}

void MpsSolver::imposeAxialFlowRate(double dt) {
  if (!fluid_.axialFlowRate_m3_s) return;
  ParticleSet& ps = s_.domain.particles;
  const bool axial = options_.axialField;
  if (!axial && s_.domain.dimension != 3) return;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    sum += axial ? ps.axialVelocity_m_s[i] : s_.predicted_m_s[i].z();
    ++count;
  }
  const double area = s_.domain.flowArea_m2;
  const double q = area * sum / static_cast<double>(count);
  // The uniform acceleration that makes the flow rate after this step equal the target: the
  // axial pressure gradient is the Lagrange multiplier of the flow-rate constraint.
  const double a = (*fluid_.axialFlowRate_m3_s - q) / (area * dt);
  s_.axialPressureGradient_Pa_m = fluid_.density_kg_m3 * a;
  // The pump's work on the fluid: the kinetic energy this uniform increment adds (the axial
  // flow's viscous dissipation is paid from it, not by the walls).
  const double dw = a * dt;
  double work = 0.0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    double& w = axial ? ps.axialVelocity_m_s[i] : s_.predicted_m_s[i].z();
    work += particleMass_kg_ * (w * dw + 0.5 * dw * dw);
    w += dw;
  }
  s_.pumpWork_J += work;
}

double MpsSolver::axialFlowRate_m3_s() const {
  const ParticleSet& ps = s_.domain.particles;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    sum += options_.axialField ? ps.axialVelocity_m_s[i] : ps.velocity_m_s[i].z();
    ++count;
  }
  return count ? s_.domain.flowArea_m2 * sum / static_cast<double>(count) : 0.0;
}

double MpsSolver::meanFluidViscosity_Pa_s() const {
  const ParticleSet& ps = s_.domain.particles;
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < ps.size(); ++i)
    if (ps.kind[i] == ParticleKind::Fluid) {
      sum += ps.viscosity_Pa_s[i];
      ++count;
    }
  return count ? sum / static_cast<double>(count) : 0.0;
}

void MpsSolver::applyGuards(double dt) {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const double l = s_.domain.spacing_m;
  const double mass = particleMass_kg_;
  // The wall takes the opposite of every impulse a guard gives a fluid particle, applied where
  // the particle meets the wall; recorded per chunk of particles and summed in particle order
  // (the same sums on any number of threads).
  std::vector<WallLoad> local(s_.loads.size());
  auto react = [&](std::vector<LoadTerm>& terms, int wall, const Vec3& at, const Vec3& dv) {
    const Wall& w = s_.domain.walls[static_cast<std::size_t>(wall)];
    const Vec3 force = -mass * dv / dt;
    const double depth = -w.surface.signedDistance_m(at, w.centre_m);
    const Vec3 xs = at + depth * w.surface.fluidNormal(at, w.centre_m);
    terms.push_back(LoadTerm{wall, LoadTerm::Guard, force, (xs - w.centre_m).cross(force)});
  };
  if (options_.collisionGuard) {
    const double limit = options_.collisionDistanceFactor * l;
    const double e = options_.collisionRestitution;
    const auto& off = s_.neighbours.offsets();
    const auto& nb = s_.neighbours.indices();
    std::vector<Vec3> kick(static_cast<std::size_t>(n), Vec3::Zero());
    const double cut2 = surelyBeyond2(limit);
    loadTerms_.gather(n, [&](int i, std::vector<LoadTerm>& terms) {
      if (ps.kind[i] != ParticleKind::Fluid) return;
      for (int s = off[i]; s < off[i + 1]; ++s) {
        const int j = nb[s];
        const Vec3 r = box_.displacement(ps.position_m[i], ps.position_m[j]);
        const double d2 = r.squaredNorm();
        if (d2 > cut2) continue;
        const double dist = std::sqrt(d2);
        if (dist >= limit || dist <= 0.0) continue;
        const Vec3 unit = r / dist;
        const double approach = (s_.predicted_m_s[i] - s_.predicted_m_s[j]).dot(unit);
        if (approach <= 0.0) continue;
        // Equal masses share the impulse; a wall is infinitely heavy and takes none of the
        // velocity, but all of the momentum.
        if (ps.kind[j] == ParticleKind::Fluid) {
          kick[i] -= 0.5 * (1.0 + e) * approach * unit;
          continue;
        }
        const Vec3 dv = -(1.0 + e) * approach * unit;
        kick[i] += dv;
        if (ps.wall[j] >= 0) react(terms, ps.wall[j], ps.position_m[j], dv);
      }
    });
    loadTerms_.sumInto(local);
#pragma omp parallel for schedule(static, detail::kParticleChunk)
    for (int i = 0; i < n; ++i) {
      if (ps.kind[i] != ParticleKind::Fluid) continue;
      s_.predicted_m_s[i] += kick[i];
      ps.position_m[i] += dt * kick[i];
      box_.wrap(ps.position_m[i]);
    }
  }
  if (options_.wallClearanceGuard) {
    const double clearance = options_.wallClearanceFactor * l;
    loadTerms_.gather(n, [&](int i, std::vector<LoadTerm>& terms) {
      if (ps.kind[i] != ParticleKind::Fluid) return;
      for (std::size_t k = 0; k < s_.domain.walls.size(); ++k) {
        const Wall& w = s_.domain.walls[k];
        const double dist = w.surface.signedDistance_m(ps.position_m[i], w.centre_m);
        if (dist >= clearance) continue;
        const Vec3 normal = w.surface.fluidNormal(ps.position_m[i], w.centre_m);
        ps.position_m[i] += (clearance - dist) * normal;
        const double vn = (s_.predicted_m_s[i] - w.rigidVelocity_m_s(ps.position_m[i])).dot(normal);
        if (vn >= 0.0) continue;
        const Vec3 dv = -vn * normal;
        s_.predicted_m_s[i] += dv;
        react(terms, static_cast<int>(k), ps.position_m[i], dv);
      }
    });
    loadTerms_.sumInto(local);
  }
  mergeLoads(s_.loads, local);
}

void MpsSolver::buildSmallPairs() {
  const ParticleSet& ps = s_.domain.particles;
  const auto& off = s_.neighbours.offsets();
  const double cut2 = surelyBeyond2(reSmall_m_);
  const double re = reSmall_m_;
  // The candidates within the cut go straight to the row's end (gatherWithin), then the ones
  // within re_small get their weights in place.
  detail::buildRows(
      static_cast<int>(ps.size()), pairBlocks_, pairOffsets_, pairs_,
      [&](int i, std::vector<Pair>& row) {
        if (ps.kind[i] == ParticleKind::Dummy) return;
        const std::size_t first = row.size();
        row.resize(first + static_cast<std::size_t>(off[i + 1] - off[i]));
        Pair* out = row.data() + first;
        const std::size_t kept = gatherWithin(i, cut2, out);
        std::size_t within = 0;
        for (std::size_t k = 0; k < kept; ++k) {
          const double dist = std::sqrt(out[k].w);
          const double w = mpsWeight(dist, re);
          out[within] = Pair{out[k].r_m, w, out[k].j, w > 0.0 ? w / (dist * dist) : 0.0};
          within += dist < re ? 1 : 0;
        }
        row.resize(first + within);
      });
}

void MpsSolver::computeNumberDensity() {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const double beta = options_.surfaceThreshold;
  const bool free = !s_.domain.closed;
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] == ParticleKind::Dummy) {
      ps.numberDensity[i] = n0Small_;
      s_.surface[i] = 0;
      continue;
    }
    double sum = 0.0;
    int neighbours = 0;
    for (int s = pairOffsets_[i]; s < pairOffsets_[i + 1]; ++s) {
      const double w = pairs_[static_cast<std::size_t>(s)].w;
      sum += w;
      neighbours += w > 0.0 ? 1 : 0;
    }
    ps.numberDensity[i] = sum;
    // Number density alone flags disordered interior particles (a P = 0 hole inside the fluid is
    // the main source of pressure noise); the neighbour count (Tanaka & Masunaga 2010) does not.
    const bool sparse = options_.surfaceCountRatio <= 0.0 ||
                        neighbours < options_.surfaceCountRatio * neighbourCount0_;
    s_.surface[i] = free && sum < beta * n0Small_ && sparse ? 1 : 0;
  }
}

int MpsSolver::numberPressureUnknowns(PressureSystem& sys) const {
  const ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  sys.unknownOf.assign(static_cast<std::size_t>(n), -1);
  int pinned = -1;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] == ParticleKind::Dummy || s_.surface[i]) continue;
    // Closed domain: one reference particle fixes the level (docs/physics.md sec. 9), never
    // clipping.
    if (s_.domain.closed && pinned < 0 && ps.kind[i] == ParticleKind::Fluid) {
      pinned = i;
      continue;
    }
    sys.unknownOf[i] = count++;
  }
  sys.particleOf.resize(static_cast<std::size_t>(count));
  for (int i = 0; i < n; ++i)
    if (sys.unknownOf[i] >= 0) sys.particleOf[sys.unknownOf[i]] = i;
  return pinned;
}

template <int D>
double MpsSolver::velocityDivergence(int i, bool normalWallFlux, bool corrected) const {
  // The velocity divergence of particle i from its pairs, in D dimensions (the strips are 2-D:
  // their 3-vectors' z components are zero, and 2 x 2 sums are the same sums).
  const ParticleSet& ps = s_.domain.particles;
  using VecD = Eigen::Matrix<double, D, 1>;
  using MatD = Eigen::Matrix<double, D, D>;
  MatD g = MatD::Zero(), moment = MatD::Zero();
  for (int s = pairOffsets_[i]; s < pairOffsets_[i + 1]; ++s) {
    const Pair& pair = pairs_[static_cast<std::size_t>(s)];
    const int j = pair.j;
    const double w = pair.w;
    if (w <= 0.0) continue;
    const VecD r = pair.r_m.head<D>();
    VecD du = (s_.predicted_m_s[j] - s_.predicted_m_s[i]).head<D>();
    // A wall moves the fluid only through its normal velocity: the tangential (spin) part of a
    // wall particle's velocity slides along the surface and carries no flux, but a discrete
    // wall lattice seen off-centre turns it into a spurious divergence of order U / l.
    const bool wallI = ps.kind[i] != ParticleKind::Fluid, wallJ = ps.kind[j] != ParticleKind::Fluid;
    if (normalWallFlux && wallI != wallJ) {
      // (the wall particles have not moved since cacheWallGeometry: walls move at the step's end)
      const std::size_t k = static_cast<std::size_t>(wallI ? i : j);
      const VecD nk = scan().wallNormal[k].head<D>();
      du = du.dot(nk) * nk;
    }
    const double f = pair.f;  // w / |r|^2, as buildSmallPairs found |r|
    g += f * du * r.transpose();
    if (corrected) moment += f * r * r.transpose();
  }
  double div = (D / n0Small_) * g.trace();
  // Corrected divergence, tr(M^-1 G): exact for a linear velocity field on any particle
  // arrangement, so a sheared layer sliding over the next (a staggered, then aligned
  // neighbourhood every l / (shear rate l)) no longer reads as a pulsing divergence.
  if (corrected && ps.kind[i] == ParticleKind::Fluid) {
    const double scale = n0Small_ / D;
    const double floor = D == 2 ? 0.25 * scale * scale : 0.25 * scale * scale * scale;
    if (moment.determinant() > floor) div = (moment.inverse() * g.transpose()).trace();
  }
  return div;
}

void MpsSolver::assemblePressureSource(double dt, PressureSystem& sys, int pinned) const {
  const ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const double rho = fluid_.density_kg_m3;
  // Source: -lap(P) = rho/dt^2 (n*-n0)/n0, or the mixed form -(rho/dt) div(u*) + gamma (same).
  std::vector<double> source(static_cast<std::size_t>(n), 0.0);
  const bool mixed = options_.mixedSource;
  const double gamma = mixed ? options_.mixedSourceGamma : 1.0;
  const bool normalWallFlux = options_.wallNormalFlux;
  // The mixed source's density term is a drift correction, not physics: its pressure scales as
  // 1/dt^2 for the same position correction, so a step cut short (a coupling or output boundary)
  // would hand the walls a pressure spike (seen: -1324 N/m on an eccentric pipe at rest for one
  // 6e-5 s step among 2.8e-4 s ones). With the stable step in its coefficient the pressure it
  // makes no longer depends on how the step was cut; the pure density source keeps dt.
  const double densityStep2 =
      mixed ? s_.densityReferenceStep_s * s_.densityReferenceStep_s : dt * dt;
  // Closed domains only: next to a free surface the moment matrix is near singular and the
  // corrected form raised the tank's pressure noise (0.013 -> 0.023 of rho g H).
  const bool correctedDivergence = options_.correctedDivergence && s_.domain.closed;
  const bool planar = s_.domain.dimension == 2;
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] == ParticleKind::Dummy || s_.surface[i]) continue;
    double b = gamma * rho / densityStep2 * (ps.numberDensity[i] - n0Small_) / n0Small_;
    if (mixed)
      b -= rho / dt *
           (planar ? velocityDivergence<2>(i, normalWallFlux, correctedDivergence)
                   : velocityDivergence<3>(i, normalWallFlux, correctedDivergence));
    source[i] = b;
  }
  if (s_.domain.closed) {
    // Compatibility of the pure-Neumann problem: the source must sum to zero.
    double mean = 0.0;
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (sys.unknownOf[i] >= 0 || i == pinned) {
        mean += source[i];
        ++m;
      }
    mean /= std::max(m, 1);
    for (int i = 0; i < n; ++i)
      if (sys.unknownOf[i] >= 0 || i == pinned) source[i] -= mean;
  }
  const int count = static_cast<int>(sys.particleOf.size());
  sys.rhs.resize(count);
  for (int k = 0; k < count; ++k) sys.rhs[k] = source[sys.particleOf[k]];
}

void MpsSolver::assemblePressureMatrix(PressureSystem& sys) const {
  const ParticleSet& ps = s_.domain.particles;
  const int count = static_cast<int>(sys.particleOf.size());
  // Matrix: a_ij = 2d/(lambda n0) w_ij, diagonal over every pressure-carrying neighbour.
  const double kLap = 2.0 * s_.domain.dimension / (lambdaSmall_m2_ * n0Small_);
  std::vector<int> colCount(static_cast<std::size_t>(count) + 1, 0);
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int k = 0; k < count; ++k) {
    const int i = sys.particleOf[k];
    int c = 1;
    for (int s = pairOffsets_[i]; s < pairOffsets_[i + 1]; ++s) {
      const Pair& pair = pairs_[static_cast<std::size_t>(s)];
      if (sys.unknownOf[pair.j] >= 0 && pair.w > 0.0) ++c;
    }
    colCount[k + 1] = c;
  }
  for (int k = 0; k < count; ++k) colCount[k + 1] += colCount[k];
  SparseMatrix& a = sys.matrix;
  a.resize(count, count);
  a.resizeNonZeros(colCount[count]);
  std::copy(colCount.begin(), colCount.end(), a.outerIndexPtr());
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int k = 0; k < count; ++k) {
    const int i = sys.particleOf[k];
    // Gathered in pair order, then each entry placed at its rank among the column's rows (the
    // number of rows below its own: the ~14 rows of a column are distinct), which is the order
    // any sort by row gives, without a comparison branch per entry.
    int* rows = a.innerIndexPtr() + colCount[k];
    double* values = a.valuePtr() + colCount[k];
    const std::size_t length = static_cast<std::size_t>(colCount[k + 1] - colCount[k]);
    int* gatheredRows = rowScratch<int>(length);
    double* gatheredValues = rowScratch<double>(length);
    int m = 0;
    double diag = 0.0;
    for (int s = pairOffsets_[i]; s < pairOffsets_[i + 1]; ++s) {
      const Pair& pair = pairs_[static_cast<std::size_t>(s)];
      const int j = pair.j;
      if (ps.kind[j] == ParticleKind::Dummy) continue;
      const double w = pair.w;
      if (w <= 0.0) continue;
      diag += kLap * w;
      if (sys.unknownOf[j] >= 0) {
        gatheredRows[m] = sys.unknownOf[j];
        gatheredValues[m] = -kLap * w;
        ++m;
      }
    }
    gatheredRows[m] = k;
    gatheredValues[m] = diag;
    ++m;
    for (int p = 0; p < m; ++p) {
      const int row = gatheredRows[p];
      int rank = 0;
      for (int q = 0; q < m; ++q) rank += gatheredRows[q] < row ? 1 : 0;
      rows[rank] = row;
      values[rank] = gatheredValues[p];
    }
  }
}

void MpsSolver::scatterPressure(const PressureSystem& sys) {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  for (int i = 0; i < n; ++i) {
    const int k = sys.unknownOf[i];
    ps.pressure_Pa[i] = k >= 0 ? sys.solution[k] : 0.0;
  }
  if (s_.domain.closed) {
    double mean = 0.0;
    int m = 0;
    for (int i = 0; i < n; ++i)
      if (ps.kind[i] == ParticleKind::Fluid) {
        mean += ps.pressure_Pa[i];
        ++m;
      }
    mean /= std::max(m, 1);
    for (int i = 0; i < n; ++i)
      if (ps.kind[i] != ParticleKind::Dummy) ps.pressure_Pa[i] -= mean;
  }
  if (options_.clampNegativePressure)
    for (double& p : ps.pressure_Pa) p = std::max(p, 0.0);
}

void MpsSolver::solvePressure(double dt, StepReport& report) {
  const ParticleSet& ps = s_.domain.particles;
  PressureSystem sys;
  const int pinned = numberPressureUnknowns(sys);
  const int count = static_cast<int>(sys.particleOf.size());
  assemblePressureSource(dt, sys, pinned);
  assemblePressureMatrix(sys);
  // Warm start for the iterative path: the last pressure relative to the reference particle, or,
  // when this step repeats a sub-step from the same start state (a later interface iteration),
  // that sub-step's last solution.
  sys.guess.resize(count);
  const std::size_t sub = static_cast<std::size_t>(subStep_);
  const std::size_t n = ps.size();
  if (options_.pressureGuessFromLastIteration && startRepeated_ &&
      sub < iterationPressure_Pa_.size() && iterationPressure_Pa_[sub].size() == n) {
    const std::vector<double>& last = iterationPressure_Pa_[sub];
    const double reference = pinned >= 0 ? last[static_cast<std::size_t>(pinned)] : 0.0;
    for (int k = 0; k < count; ++k) sys.guess[k] = last[sys.particleOf[k]] - reference;
  } else {
    const double reference = pinned >= 0 ? ps.pressure_Pa[pinned] : 0.0;
    for (int k = 0; k < count; ++k) sys.guess[k] = ps.pressure_Pa[sys.particleOf[k]] - reference;
  }

  PressureSolver::Kind kind = PressureSolver::Kind::Cholmod;
  if (options_.ppeSolver == PpeSolverKind::ConjugateGradient ||
      (options_.ppeSolver == PpeSolverKind::Auto && s_.domain.dimension == 3))
    kind = PressureSolver::Kind::ConjugateGradient;
  const auto t0 = Clock::now();
  const PressureSolveInfo info =
      ppe_->solve(sys, kind, options_.cgTolerance, options_.cgMaxIterations);
  report.ppeTime_s = secondsSince(t0);
  report.ppeUnknowns = count;
  report.ppeIterations = info.iterations;
  report.ppeRelativeResidual = info.relativeResidual;
  report.ppeSymbolicReused = info.symbolicReused;
  report.ppeOrderingReused = info.orderingReused;
  report.ppeFactorReused = info.factorReused;
  if (sub < kRememberedSubSteps && options_.pressureGuessFromLastIteration) {
    if (iterationPressure_Pa_.size() <= sub) iterationPressure_Pa_.resize(sub + 1);
    std::vector<double>& kept = iterationPressure_Pa_[sub];
    kept.assign(n, 0.0);
    for (int k = 0; k < count; ++k) kept[sys.particleOf[k]] = sys.solution[k];
  }
  scatterPressure(sys);
}

void MpsSolver::correctVelocity(double dt) {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const int d = s_.domain.dimension;
  const double rho = fluid_.density_kg_m3;
  const bool corrected = options_.correctedGradient;
  const bool useMin = options_.minPressureGradient;
  std::vector<Vec3> gradient(static_cast<std::size_t>(n), Vec3::Zero());
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    double pRef = ps.pressure_Pa[i];
    if (useMin)
      for (int s = pairOffsets_[i]; s < pairOffsets_[i + 1]; ++s) {
        const int j = pairs_[static_cast<std::size_t>(s)].j;
        if (ps.kind[j] != ParticleKind::Dummy) pRef = std::min(pRef, ps.pressure_Pa[j]);
      }
    Vec3 g = Vec3::Zero();
    Eigen::Matrix3d moment = Eigen::Matrix3d::Zero();
    for (int s = pairOffsets_[i]; s < pairOffsets_[i + 1]; ++s) {
      const Pair& pair = pairs_[static_cast<std::size_t>(s)];
      const int j = pair.j;
      if (ps.kind[j] == ParticleKind::Dummy) continue;
      const Vec3& r = pair.r_m;
      if (pair.w <= 0.0) continue;
      const double f = pair.f;  // w / |r|^2
      g += f * (ps.pressure_Pa[j] - pRef) * r;
      if (corrected) moment += f * r * r.transpose();
    }
    Vec3 grad = (d / n0Small_) * g;
    if (corrected && !s_.surface[i]) {
      // Khayyer & Gotoh corrected gradient: grad = M^-1 g with M = sum w r r^T / r^2; kept only
      // where M is well conditioned (near a free surface it is not, and the plain form is used).
      const double scale = n0Small_ / d;
      if (d == 2) {
        const Eigen::Matrix2d m2 = moment.topLeftCorner<2, 2>();
        if (m2.determinant() > 0.25 * scale * scale) {
          const Eigen::Vector2d sol = m2.inverse() * g.head<2>();
          grad = Vec3(sol.x(), sol.y(), 0.0);
        }
      } else if (moment.determinant() > 0.25 * scale * scale * scale) {
        grad = moment.inverse() * g;
      }
    }
    gradient[i] = grad;
  }
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    const Vec3 correction = -dt / rho * gradient[i];
    ps.velocity_m_s[i] = s_.predicted_m_s[i] + correction;
    ps.position_m[i] += dt * correction;
    box_.wrap(ps.position_m[i]);
  }
}

void MpsSolver::enforceKinematicMomentum(double dt) {
  if (!options_.kinematicMomentum || !s_.domain.closed || s_.domain.periodic[0] ||
      s_.domain.periodic[1])
    return;
  // Fluid enclosed by circular walls only (annulus, pipe bore): incompressibility fixes the
  // in-plane momentum of the fluid by the walls' motion alone,
  //   integral of u dA = sum over walls of (+-) V_wall * (area the wall encloses),
  // + for a wall that holds the fluid inside (the hole), - for one the fluid surrounds (the pipe).
  double enclosed = 0.0;
  Vec3 required = Vec3::Zero();
  for (const Wall& w : s_.domain.walls) {
    if (w.surface.type != WallSurface::Type::Cylinder) return;
    const double area = std::numbers::pi * w.surface.radius_m * w.surface.radius_m;
    const double sign = w.surface.fluidOutside ? -1.0 : 1.0;
    enclosed += sign * area;
    required += sign * area * Vec3(w.velocity_m_s.x(), w.velocity_m_s.y(), 0.0);
  }
  if (!(enclosed > 0.0)) return;
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  Vec3 mean = Vec3::Zero(), centroid = Vec3::Zero();
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (ps.kind[i] == ParticleKind::Fluid) {
      mean += ps.velocity_m_s[i];
      centroid += ps.position_m[i];
      ++count;
    }
  if (count == 0) return;
  mean /= count;
  centroid /= count;
  // The particle PPE enforces this only weakly (a linear pressure field is nearly in its null
  // space), so a whole-ring sloshing mode of the fluid could grow and push the pipe sideways
  // with a uniform pressure gradient. The missing part is applied as the uniform pressure
  // gradient it takes: delta u = -(dt / rho) grad P, P = -(rho / dt) delta u . (x - centroid),
  // added to every pressure so that the wall loads carry it.
  Vec3 delta = required / enclosed - mean;
  delta.z() = 0.0;
  const double rho = fluid_.density_kg_m3;
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] == ParticleKind::Dummy) continue;
    ps.pressure_Pa[i] -= rho / dt * delta.dot(box_.displacement(centroid, ps.position_m[i]));
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    ps.velocity_m_s[i] += delta;
    ps.position_m[i] += dt * delta;
    box_.wrap(ps.position_m[i]);
  }
}

void MpsSolver::accumulatePressureLoads() {
  const ParticleSet& ps = s_.domain.particles;
  // Recorded per chunk and added to the loads in particle order (LoadTerms): the sums of a
  // serial loop, on any number of threads.
  loadTerms_.gather(static_cast<int>(ps.size()), [&](int j, std::vector<LoadTerm>& terms) {
    if (ps.surfaceElement_m[j] <= 0.0) return;
    const Wall& w = s_.domain.walls[ps.wall[j]];
    // Surface integral of the first wall layer's pressure: F = -sum P n_fluid dA. (The wall
    // particles have not moved since cacheWallGeometry: walls move at the step's end.)
    const Vec3& normal = scan().wallNormal[static_cast<std::size_t>(j)];
    const double area = ps.surfaceElement_m[j];
    Vec3 force = -ps.pressure_Pa[j] * area * normal;
    const Vec3 xs = ps.position_m[j] + scan().wallDepth_m[static_cast<std::size_t>(j)] * normal;
    terms.push_back(
        LoadTerm{ps.wall[j], LoadTerm::Pressure, force, (xs - w.centre_m).cross(force)});
    if (w.omega_rad_s == 0.0) return;
    // The pair exchange of the Laplacian carries mu (grad u) n only; the traction is
    // mu (grad u + grad u^T) n. At a no-slip rigid wall grad u^T n is known from the wall's own
    // motion: mu W^T n = -mu omega (z x n), W the spin tensor (zero for pure translation).
    // mu: the mean over the fluid within re (small) of the wall particle.
    double mu = 0.0;
    int count = 0;
    for (int s = pairOffsets_[j]; s < pairOffsets_[j + 1]; ++s) {
      const int i = pairs_[static_cast<std::size_t>(s)].j;
      if (ps.kind[i] != ParticleKind::Fluid) continue;
      mu += ps.viscosity_Pa_s[i];
      ++count;
    }
    if (count == 0) return;
    mu /= count;
    const Vec3 tangent = Vec3::UnitZ().cross(normal);
    force = -mu * w.omega_rad_s * area * tangent;
    terms.push_back(LoadTerm{ps.wall[j], LoadTerm::Viscous, force, (xs - w.centre_m).cross(force)});
  });
  loadTerms_.sumInto(s_.loads);
}

void MpsSolver::shiftParticles(double dt) {
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const int d = s_.domain.dimension;
  const double l = s_.domain.spacing_m;
  double speed = 0.0;
#pragma omp parallel for schedule(static, detail::kParticleChunk) reduction(max : speed)
  for (int i = 0; i < n; ++i) speed = std::max(speed, ps.velocity_m_s[i].norm());
  if (speed <= 0.0) return;
  const double diffusion = options_.shiftingCoefficient * l * speed * dt;
  const double cap = options_.maxShiftFactor * l;
  const auto& off = s_.neighbours.offsets();
  std::vector<Vec3> shift(static_cast<std::size_t>(n), Vec3::Zero());
  const double cut2 = surelyBeyond2(reSmall_m_);
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid || s_.surface[i]) continue;
    bool nearSurface = false;
    Vec3 gradC = Vec3::Zero();
    Pair* near = rowScratch<Pair>(static_cast<std::size_t>(off[i + 1] - off[i]));
    const std::size_t kept = gatherWithin(i, cut2, near);
    for (std::size_t q = 0; q < kept; ++q) {
      const int j = near[q].j;
      const Vec3& r = near[q].r_m;
      const double dist = std::sqrt(near[q].w);
      const double w = mpsWeight(dist, reSmall_m_);
      if (w <= 0.0) continue;
      if (s_.surface[j]) nearSurface = true;
      gradC += w / (dist * dist) * r;
    }
    // Shifting towards a free surface would spray particles off it: skip its neighbourhood.
    if (nearSurface) continue;
    gradC *= d / n0Small_;
    Vec3 delta = -diffusion * gradC;
    const double len = delta.norm();
    if (len > cap) delta *= cap / len;
    shift[i] = delta;
  }
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    ps.position_m[i] += shift[i];
    box_.wrap(ps.position_m[i]);
  }
}

void MpsSolver::relaxParticles(int iterations) {
  // Particle packing before the run: the shifting operator alone (no physics) moves fluid
  // particles down the concentration gradient, filling the voids that cutting a lattice by a
  // curved, offset wall leaves; without it the first PPE sees those voids as huge density errors.
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  const int d = s_.domain.dimension;
  const double l = s_.domain.spacing_m;
  const double clearance = options_.wallClearanceFactor * l;
  std::vector<Vec3> shift(static_cast<std::size_t>(n), Vec3::Zero());
  for (int it = 0; it < iterations; ++it) {
    if (it % 4 == 0) s_.neighbours.build(ps.position_m, reSmall_m_ + l, d, box_, neighbourWork_);
    const auto& off = s_.neighbours.offsets();
    const auto& nb = s_.neighbours.indices();
#pragma omp parallel for schedule(static, detail::kParticleChunk)
    for (int i = 0; i < n; ++i) {
      shift[i] = Vec3::Zero();
      if (ps.kind[i] != ParticleKind::Fluid) continue;
      Vec3 gradC = Vec3::Zero();
      for (int s = off[i]; s < off[i + 1]; ++s) {
        const Vec3 r = box_.displacement(ps.position_m[i], ps.position_m[nb[s]]);
        const double dist = r.norm();
        const double w = mpsWeight(dist, reSmall_m_);
        if (w > 0.0) gradC += w / (dist * dist) * r;
      }
      Vec3 delta = -0.2 * l * l * (d / n0Small_) * gradC;
      const double len = delta.norm();
      if (len > 0.05 * l) delta *= 0.05 * l / len;
      shift[i] = delta;
    }
#pragma omp parallel for schedule(static, detail::kParticleChunk)
    for (int i = 0; i < n; ++i) {
      if (ps.kind[i] != ParticleKind::Fluid) continue;
      ps.position_m[i] += shift[i];
      for (const Wall& w : s_.domain.walls) {
        const double dist = w.surface.signedDistance_m(ps.position_m[i], w.centre_m);
        if (dist < clearance)
          ps.position_m[i] +=
              (clearance - dist) * w.surface.fluidNormal(ps.position_m[i], w.centre_m);
      }
      box_.wrap(ps.position_m[i]);
    }
  }
  s_.builtAt.clear();
  s_.stableStepCache_s = -1.0;
}

bool MpsSolver::refreshNeighbours() {
  const ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  // Verlet list: the search radius carries a skin, and the list is rebuilt only once some
  // particle (fluid or moving wall) has moved half the skin since the last build.
  const double skin = options_.neighbourSkinFactor * s_.domain.spacing_m;
  double maxMove2 = 0.0;
  if (s_.builtAt.size() == ps.size()) {
#pragma omp parallel for schedule(static, detail::kParticleChunk) reduction(max : maxMove2)
    for (int i = 0; i < n; ++i)
      maxMove2 =
          std::max(maxMove2, box_.displacement(s_.builtAt[i], ps.position_m[i]).squaredNorm());
  }
  // The list is read at re (large) before this step moves the particles (the viscous terms) and
  // at re (small) or less after it (pairs, shifting, guards, shear rate). Two particles close in
  // by at most twice the largest move since the build, and a step moves them by at most ~0.25 l
  // more (Courant 0.2 plus the pressure correction); the large radius's margin over the small
  // one covers that too.
  const double l = s_.domain.spacing_m;
  const double moved = std::sqrt(maxMove2);
  if (s_.builtAt.size() == ps.size() && 2.0 * moved <= skin &&
      2.0 * (moved + 0.25 * l) <= skin + (reLarge_m_ - reSmall_m_))
    return false;
  s_.neighbours.build(ps.position_m, reLarge_m_ + skin, s_.domain.dimension, box_, neighbourWork_,
                      &ps.kind);
  s_.builtAt = ps.position_m;
  return true;
}

StepReport MpsSolver::step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError("fluid.timeStep_s", "must be positive and finite");
  s_.densityReferenceStep_s = std::max(dt, stableTimeStep_s());
  if (atSetState_) subStep_ = 0;
  const auto t0 = Clock::now();
  StepReport report;
  report.timeStep_s = dt;
  for (WallLoad& l : s_.loads) l = WallLoad{};
  ParticleSet& ps = s_.domain.particles;
  const int n = static_cast<int>(ps.size());
  if (refreshNeighbours()) ++report.neighbourBuilds;
  computeViscosity();
  predictVelocity(dt);
  imposeAxialFlowRate(dt);
#pragma omp parallel for schedule(static, detail::kParticleChunk)
  for (int i = 0; i < n; ++i) {
    if (ps.kind[i] != ParticleKind::Fluid) continue;
    ps.position_m[i] += dt * s_.predicted_m_s[i];
    box_.wrap(ps.position_m[i]);
  }
  applyGuards(dt);
  buildSmallPairs();
  computeNumberDensity();
  solvePressure(dt, report);
  correctVelocity(dt);
  enforceKinematicMomentum(dt);
  accumulatePressureLoads();
  if (options_.particleShifting) shiftParticles(dt);
  for (int i = 0; i < n; ++i) report.surfaceParticles += s_.surface[i];
  // Walls advance with their own velocity; the coupling may overwrite the centre next step.
  for (Wall& w : s_.domain.walls) w.centre_m += dt * w.velocity_m_s;
  updateWallParticles();
  s_.stableStepCache_s = -1.0;
  s_.time_s += dt;
  double maxSpeed = 0.0;
#pragma omp parallel for schedule(static, detail::kParticleChunk) reduction(max : maxSpeed)
  for (int i = 0; i < n; ++i) {
    const double v = ps.velocity_m_s[i].norm();
    // A NaN would lose every comparison: count it as infinite, so that the check below sees it.
    maxSpeed = std::isfinite(v) ? std::max(maxSpeed, v) : std::numeric_limits<double>::infinity();
  }
  report.maxSpeed_m_s = maxSpeed;
  if (!std::isfinite(report.maxSpeed_m_s))
    throw std::runtime_error("MPS step diverged at t = " + formatNumber(s_.time_s) + " s");
  atSetState_ = false;
  ++subStep_;
  report.stepTime_s = secondsSince(t0);
  return report;
}

}  // namespace annulus::fluid
