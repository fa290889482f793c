#include "annulus/coupling/coupled_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <stdexcept>
#include <string>

#include "annulus/core/error.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace annulus::coupling {

using structure::kDofPerNode;
using structure::kPhi;
using structure::kX;
using structure::kY;
using structure::kZ;

namespace {

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// Strips go to threads whole when there are enough of them to keep every thread busy; fewer
// strips than threads are taken one at a time, each with all threads in its own particle loops.
// (An outer region over 1 strip on 2 threads left one thread idle at its barrier and ran the
// strip's loops on one, nested regions being inactive: 2 threads were no faster than 1. An outer
// region made inactive by an if clause is no better: libgomp then starts a new team of threads
// for every inner region, 0.4 ms each on this machine.)
template <class Body>
void forEachStrip(int owned, Body&& body) {
#ifdef _OPENMP
  if (owned >= omp_get_max_threads() && owned > 1) {
#pragma omp parallel for schedule(dynamic)
    for (int i = 0; i < owned; ++i) body(i);
    return;
  }
#endif
  for (int i = 0; i < owned; ++i) body(i);
}

// Per-strip values (and a few scalars before them) summed over the ranks: each rank fills the
// strips it owns and leaves -0.0 elsewhere (x + -0.0 == x exactly), so the sum is the serial
// result bit for bit, on every rank (strip_comm.hpp). Laid out as the scalars, then one field's
// strips after another.
class RankSum {
 public:
  RankSum(int scalars, int fields, int strips)
      : scalars_(static_cast<std::size_t>(scalars)),
        strips_(static_cast<std::size_t>(strips)),
        buf_(scalars_ + static_cast<std::size_t>(fields) * strips_, -0.0) {}
  double& scalar(int i) { return buf_[static_cast<std::size_t>(i)]; }
  double& at(int field, int strip) {
    return buf_[scalars_ + static_cast<std::size_t>(field) * strips_ +
                static_cast<std::size_t>(strip)];
  }
  void reduce(StripComm& comm) { comm.allreduceSum(buf_.data(), static_cast<int>(buf_.size())); }

 private:
  std::size_t scalars_, strips_;
  std::vector<double> buf_;
};

}  // namespace

CoupledSolver::CoupledSolver(const CoupledModel& m, const structure::SolverOptions& so,
                             CouplingOptions co)
    : options_(std::move(co)),
      aitken_(0.5, 1.0),
      iqn_(options_.quasiNewtonInitialOmega, options_.quasiNewtonReuseSteps,
           options_.quasiNewtonFilter) {
  comm_ = options_.comm ? options_.comm : std::make_shared<StripComm>();
  ProblemList pl;
  pl.requireRange("coupling.tolerance", options_.tolerance, 0.0, 1.0, "", true);
  pl.requireRange("coupling.quasi_newton_initial_omega", options_.quasiNewtonInitialOmega, 0.0, 1.0,
                  "", true);
  if (options_.quasiNewtonReuseSteps < 0 || options_.quasiNewtonReuseSteps > 100)
    pl.add("coupling.quasi_newton_reuse_steps", "value " +
                                                    std::to_string(options_.quasiNewtonReuseSteps) +
                                                    " out of range; allowed [0, 100]");
  pl.requireRange("coupling.quasi_newton_filter", options_.quasiNewtonFilter, 0.0, 1.0, "", false,
                  true);
  if (options_.maxIterations < 1 || options_.maxIterations > 1000)
    pl.add("coupling.max_iterations",
           "value " + std::to_string(options_.maxIterations) + " out of range; allowed [1, 1000]");
  pl.throwIfAny();

  structure_ = std::make_unique<structure::StructureSolver>(m.structureModel, so);
  const int nodes = m.structureModel.nodes;

  std::vector<double> nodeZ;
  for (int i = 0; i < nodes; ++i) nodeZ.push_back(i * m.structureModel.length_m() / (nodes - 1));
  map_ = std::make_unique<StripMap>(m.structureModel.length_m(), m.strips, nodeZ);
  for (int k = 0; k < map_->strips(); ++k)
    if (comm_->owns(k)) owned_.push_back(k);

  clearance_m_ = m.radialClearance_m;
  maxFluidOffset_m_ = clearance_m_ - 2.0 * m.stripSection.spacing_m;
  fluidProps_ = m.fluidProperties;
  mpsOptions_.axialField = true;  // 2.5-D: the axial flow is carried as a field
  annulusSpec_ = m.stripSection;
  reports_.resize(static_cast<std::size_t>(m.strips));
  buildStrips();

  h_ = options_.couplingStep_s > 0 ? options_.couplingStep_s
                                   : std::min(structure_->defaultTimeStep_s(), 5e-4);
  load_ = Eigen::VectorXd::Zero(kDofPerNode * nodes);
}

void CoupledSolver::buildStrips() {
  // Concentric: relocateStrips() moves each wall to the settled pipe afterwards.
  fluid_.clear();
  accepted_.clear();
  for (int k = 0; k < map_->strips(); ++k) {
    fluid_.push_back(std::make_unique<fluid::MpsSolver>(fluid::makeAnnulus2d(annulusSpec_),
                                                        fluidProps_, mpsOptions_));
    reports_[static_cast<std::size_t>(k)].z_m = map_->stations()[static_cast<std::size_t>(k)].z_m;
    reports_[static_cast<std::size_t>(k)].particles =
        static_cast<int>(fluid_.back()->particles().size());
  }
}

bool CoupledSolver::settleStatic() {
  const bool ok = structure_->settleStatic();
  relocateStrips();
  return ok;
}

Eigen::Vector2d CoupledSolver::stripOffset(const Eigen::Vector2d& e, Eigen::Matrix2d* jacobian,
                                           bool* limited) const {
  const double r = e.norm(), rMax = maxFluidOffset_m_;
  if (jacobian) jacobian->setIdentity();
  if (limited) *limited = false;
  // Identity up to r1, then r1 + (rMax - r1) tanh((r - r1) / (rMax - r1)): C1 at r1, below rMax.
  const double r1 = std::max(0.5 * rMax, rMax - 0.5 * annulusSpec_.spacing_m);
  if (r <= r1 || !(r > 0)) return e;
  if (limited) *limited = true;
  const double band = rMax - r1, th = std::tanh((r - r1) / band);
  const double sr = r1 + band * th, dsr = 1.0 - th * th;
  const Eigen::Vector2d n = e / r;
  if (jacobian)
    *jacobian =
        dsr * n * n.transpose() + (sr / r) * (Eigen::Matrix2d::Identity() - n * n.transpose());
  return sr * n;
}

void CoupledSolver::relocateStrips() {
  // The strips are built concentric (an eccentric particle start next to the wall gives an
  // indefinite PPE); a settled pipe lies off-centre. Its inner wall is moved there gradually, at
  // most 2 % of a spacing per fluid step, and the fluid is let rest: a jump of the wall through
  // the particles would overlap them and blow the pressure up.
  const int nodes = structure_->model().nodes;
  const Eigen::VectorXd& q = structure_->positions();
  Eigen::VectorXd x(nodes), y(nodes);
  for (int i = 0; i < nodes; ++i) {
    x(i) = q(kDofPerNode * i + kX);
    y(i) = q(kDofPerNode * i + kY);
  }
  const Eigen::VectorXd sx = map_->toStrips(x), sy = map_->toStrips(y);
  const int K = map_->strips();
  auto targetOf = [&](int k) {
    return stripOffset(Eigen::Vector2d(sx(k), sy(k)), nullptr, nullptr);
  };
  // The eccentricity follows from the structure alone: every rank sets it for every strip.
  for (int k = 0; k < K; ++k)
    reports_[static_cast<std::size_t>(k)].eccentricity = targetOf(k).norm() / clearance_m_;
  const int owned = static_cast<int>(owned_.size());
  std::exception_ptr failure;
  forEachStrip(owned, [&](int i) {
    try {
      const int k = owned_[static_cast<std::size_t>(i)];
      fluid::MpsSolver& strip = *fluid_[static_cast<std::size_t>(k)];
      const Eigen::Vector2d target = targetOf(k);
      const int wall = strip.wallIndex("inner");
      // A fixed, slow wall speed (1 cm/s, squeeze flow far below the spin's speeds), at most 2 % of
      // a spacing per step: a speed tied to the step would feed back through the CFL limit.
      const double speed_m_s = 0.01;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      const Eigen::Vector2d dir =
          target.norm() > 0 ? Eigen::Vector2d(target.normalized()) : Eigen::Vector2d::Zero();
      for (double left = target.norm(); left > 1e-12;) {
        const double dt = std::min({strip.stableTimeStep_s(),
                                    0.02 * annulusSpec_.spacing_m / speed_m_s, left / speed_m_s});
        strip.setWallMotion(wall, fluid::Vec3(c.x(), c.y(), 0.0),
                            fluid::Vec3(speed_m_s * dir.x(), speed_m_s * dir.y(), 0.0), 0.0);
        strip.step(dt);
        c += speed_m_s * dt * dir;
        left -= speed_m_s * dt;
      }
      c = target;
      for (int i = 0; i < 50; ++i) {
        strip.setWallMotion(wall, fluid::Vec3(c.x(), c.y(), 0.0), fluid::Vec3::Zero(), 0.0);
        strip.step(strip.stableTimeStep_s());
      }
      strip.setWallMotion(wall, fluid::Vec3(c.x(), c.y(), 0.0), fluid::Vec3::Zero(), 0.0);
    } catch (...) {
#pragma omp critical(annulus_coupling_failure)
      if (!failure) failure = std::current_exception();
    }
  });
  agreeOnFailure(failure, "moving the strips to the settled pipe");
  accepted_.clear();
}

void CoupledSolver::agreeOnFailure(std::exception_ptr failure, const char* what) {
  if (comm_->size() == 1) {
    if (failure) std::rethrow_exception(failure);
    return;
  }
  // Every rank learns whether any failed (and the highest failed rank) before any throws.
  double flag[2] = {failure ? 1.0 : 0.0, failure ? static_cast<double>(comm_->rank()) : -1.0};
  comm_->allreduceMax(flag, 2);
  if (flag[0] == 0.0) return;
  if (failure) {
    try {
      std::rethrow_exception(failure);
    } catch (const std::exception& e) {
      throw StripFailure(e.what(), true);
    } catch (...) {
      throw StripFailure(std::string(what) + ": unknown exception", true);
    }
  }
  throw StripFailure(std::string(what) + ": a fluid strip failed on MPI rank " +
                         std::to_string(static_cast<int>(flag[1])) +
                         " (its message is on its stderr)",
                     false);
}

bool CoupledSolver::cancelledEverywhere() const {
  if (!options_.cancelled) return false;
  double c = options_.cancelled() ? 1.0 : 0.0;
  comm_->allreduceMax(&c, 1);  // a rank alone would leave the others waiting in a collective
  return c > 0.0;
}

int CoupledSolver::particles() const {
  int n = 0;
  for (const auto& r : reports_) n += r.particles;
  return n;
}

double CoupledSolver::fluidTorque_Nm() const { return lastFluidTorque_Nm_; }
Eigen::Vector2d CoupledSolver::fluidForce_N() const { return lastFluidForce_N_; }
double CoupledSolver::fluidPower_W() const { return lastFluidPower_W_; }

// The strips' kinematics at both ends of a coupling step: the tributary averages of the nodes'
// lateral positions and velocities, and the spin rate at the end.
struct CoupledSolver::StripKinematics {
  Eigen::VectorXd x0_m, y0_m, x1_m, y1_m, spin_rad_s, u0_m_s, v0_m_s, u1_m_s, v1_m_s;
};

// Per-strip loads of the fluid on the pipe, per unit length.
struct CoupledSolver::StripLoads {
  Eigen::VectorXd x_N_m, y_N_m, torque_Nm_m, axial_N_m;
  explicit StripLoads(int strips)
      : x_N_m(strips), y_N_m(strips), torque_Nm_m(strips), axial_N_m(strips) {}
};

// Fluid steps and how their pressure solves went, per strip and then summed (in strip order).
struct CoupledSolver::FluidStepCounts {
  long long steps = 0, reuses = 0, reuseIterations = 0, others = 0;
  double reuseTime_s = 0.0, otherTime_s = 0.0;

  void addSolve(const fluid::StepReport& rep) {
    if (rep.ppeFactorReused) {
      ++reuses;
      reuseIterations += rep.ppeIterations;
      reuseTime_s += rep.ppeTime_s;
    } else if (rep.ppeUnknowns > 0) {
      ++others;
      otherTime_s += rep.ppeTime_s;
    }
  }
  void add(const FluidStepCounts& c) {
    steps += c.steps;
    reuses += c.reuses;
    reuseIterations += c.reuseIterations;
    others += c.others;
    reuseTime_s += c.reuseTime_s;
    otherTime_s += c.otherTime_s;
  }
};

CoupledSolver::StripKinematics CoupledSolver::stripKinematics(const Eigen::VectorXd& q0,
                                                              const Eigen::VectorXd& v0,
                                                              const Eigen::VectorXd& q1,
                                                              const Eigen::VectorXd& v1) const {
  const int nodes = structure_->model().nodes;
  auto field = [&](const Eigen::VectorXd& src, int dof) {
    Eigen::VectorXd out(nodes);
    for (int i = 0; i < nodes; ++i) out(i) = src(kDofPerNode * i + dof);
    return map_->toStrips(out);
  };
  return {field(q0, kX), field(q0, kY), field(q1, kX), field(q1, kY), field(v1, kPhi),
          field(v0, kX), field(v0, kY), field(v1, kX), field(v1, kY)};
}

CoupledSolver::FluidStepCounts CoupledSolver::advanceStrip(int k, const StripKinematics& kin,
                                                           double h, StripLoads& loads) {
  fluid::MpsSolver& strip = *fluid_[static_cast<std::size_t>(k)];
  FluidStepCounts counts;
  // Held off the wall by two spacings (contact is the structure's): both ends of the step go
  // through the strip-offset map (stripOffset), whose Jacobian maps the load back.
  bool limited0 = false, limited1 = false;
  Eigen::Matrix2d j0, j1;
  Eigen::Vector2d c = stripOffset(Eigen::Vector2d(kin.x0_m(k), kin.y0_m(k)), &j0, &limited0);
  const Eigen::Vector2d cEnd =
      stripOffset(Eigen::Vector2d(kin.x1_m(k), kin.y1_m(k)), &j1, &limited1);
  const bool clamped = limited0 || limited1;
  const Eigen::Vector2d c0 = c;
  // The wall moves linearly from its start to its end position while its velocity goes
  // linearly from the structure's start to end velocity (the fluid feels the change of
  // velocity, i.e. the structure's acceleration); when clamped, the clamped path's velocity.
  const Eigen::Vector2d u0(kin.u0_m_s(k), kin.v0_m_s(k)), u1(kin.u1_m_s(k), kin.v1_m_s(k));
  const double spin = kin.spin_rad_s(k);
  const int wall = strip.wallIndex("inner");
  double done = 0.0;
  fluid::Vec3 force = fluid::Vec3::Zero();
  double torque = 0.0;
  while (done < h * (1 - 1e-12)) {
    // Equal substeps (no short remainder): MPS pressure carries the ratio of the last step to
    // this one (the divergence the last motion left, over dt), so a sliver of a step would
    // hand the pipe a pressure spike.
    const double left = h - done;
    const double dt = left / std::max(1.0, std::ceil(left / strip.stableTimeStep_s() - 1e-9));
    const double s1 = (done + dt) / h;
    Eigen::Vector2d u = (1 - s1) * u0 + s1 * u1;
    // Held at the clamp, the strip's wall follows the clamped path, not the structure: its
    // velocity must be that path's, or the fluid (which sees the wall's normal velocity in the
    // PPE source) is squeezed by a wall that moves in its velocity but not in its position.
    if (clamped) u = (cEnd - c0) / h;
    strip.setWallMotion(wall, fluid::Vec3(c.x(), c.y(), 0.0), fluid::Vec3(u.x(), u.y(), 0.0), spin);
    counts.addSolve(strip.step(dt));
    c = c0 + s1 * (cEnd - c0);
    const fluid::WallLoad& ld = strip.wallLoad(wall);
    force += ld.force_N() * dt;
    torque += ld.torque_Nm.z() * dt;
    done += dt;
    ++counts.steps;
  }
  strip.setWallMotion(wall, fluid::Vec3(c.x(), c.y(), 0.0), fluid::Vec3(u1.x(), u1.y(), 0.0), spin);
  loads.x_N_m(k) = force.x() / h;
  loads.y_N_m(k) = force.y() / h;
  loads.torque_Nm_m(k) = torque / h;
  loads.axial_N_m(k) = force.z() / h;
  StripReport& r = reports_[static_cast<std::size_t>(k)];
  r.force_N_m = Eigen::Vector2d(loads.x_N_m(k), loads.y_N_m(k));
  r.torque_Nm_m = loads.torque_Nm_m(k);
  r.axialDrag_N_m = loads.axial_N_m(k);
  r.eccentricity = c.norm() / clearance_m_;
  r.offsetClamped = clamped;
  // The strip's wall moved by J (e1 - e0), so its load reaches the pipe as J^T F (J symmetric,
  // taken at mid-step): the work the fluid receives is the work its load does on the pipe.
  if (clamped) {
    const Eigen::Vector2d f = 0.5 * (j0 + j1) * Eigen::Vector2d(loads.x_N_m(k), loads.y_N_m(k));
    loads.x_N_m(k) = f.x();
    loads.y_N_m(k) = f.y();
    r.force_N_m = f;
  }
  return counts;
}

CoupledSolver::FluidStepCounts CoupledSolver::advanceOwnedStrips(const StripKinematics& kin,
                                                                 double h, StripLoads& loads) {
  const int owned = static_cast<int>(owned_.size());
  std::exception_ptr failure;
  std::vector<FluidStepCounts> countsOf(static_cast<std::size_t>(owned));
  forEachStrip(owned, [&](int i) {
    try {
      countsOf[static_cast<std::size_t>(i)] =
          advanceStrip(owned_[static_cast<std::size_t>(i)], kin, h, loads);
    } catch (...) {
      // No exception may leave an OpenMP region: keep the first and rethrow after the loop.
#pragma omp critical(annulus_coupling_failure)
      if (!failure) failure = std::current_exception();
    }
  });
  FluidStepCounts total;
  for (const FluidStepCounts& c : countsOf) total.add(c);
  agreeOnFailure(failure, "advancing the fluid strips");
  return total;
}

void CoupledSolver::shareStripLoads(StripLoads& loads, FluidStepCounts& counts) {
  // The counts first (a count is exact in a double far beyond any run's; the times are summed
  // over the ranks: CPU seconds of the solves), then six fields per strip.
  enum Field { kLoadX, kLoadY, kTorque, kEccentricity, kClamped, kAxial, kFields };
  RankSum sum(6, kFields, map_->strips());
  sum.scalar(0) = static_cast<double>(counts.steps);
  sum.scalar(1) = static_cast<double>(counts.reuses);
  sum.scalar(2) = static_cast<double>(counts.reuseIterations);
  sum.scalar(3) = static_cast<double>(counts.others);
  sum.scalar(4) = counts.reuseTime_s;
  sum.scalar(5) = counts.otherTime_s;
  for (const int k : owned_) {
    const StripReport& r = reports_[static_cast<std::size_t>(k)];
    sum.at(kLoadX, k) = loads.x_N_m(k);
    sum.at(kLoadY, k) = loads.y_N_m(k);
    sum.at(kTorque, k) = loads.torque_Nm_m(k);
    sum.at(kEccentricity, k) = r.eccentricity;
    sum.at(kClamped, k) = r.offsetClamped ? 1.0 : 0.0;
    sum.at(kAxial, k) = loads.axial_N_m(k);
  }
  sum.reduce(*comm_);
  counts.steps = std::llround(sum.scalar(0));
  counts.reuses = std::llround(sum.scalar(1));
  counts.reuseIterations = std::llround(sum.scalar(2));
  counts.others = std::llround(sum.scalar(3));
  counts.reuseTime_s = sum.scalar(4);
  counts.otherTime_s = sum.scalar(5);
  for (int k = 0; k < map_->strips(); ++k) {
    loads.x_N_m(k) = sum.at(kLoadX, k);
    loads.y_N_m(k) = sum.at(kLoadY, k);
    loads.torque_Nm_m(k) = sum.at(kTorque, k);
    loads.axial_N_m(k) = sum.at(kAxial, k);
    StripReport& r = reports_[static_cast<std::size_t>(k)];
    r.force_N_m = Eigen::Vector2d(loads.x_N_m(k), loads.y_N_m(k));
    r.torque_Nm_m = loads.torque_Nm_m(k);
    r.eccentricity = sum.at(kEccentricity, k);
    r.offsetClamped = sum.at(kClamped, k) > 0.5;
    r.axialDrag_N_m = loads.axial_N_m(k);
  }
}

void CoupledSolver::addFluidStatistics(const FluidStepCounts& counts, double fluidTime_s) {
  stats_.fluidTime_s += fluidTime_s;
  stats_.fluidSteps += counts.steps;
  stats_.ppeFactorReuses += counts.reuses;
  stats_.ppeFactorReuseIterations += counts.reuseIterations;
  stats_.ppeOtherSolves += counts.others;
  stats_.ppeFactorReuseTime_s += counts.reuseTime_s;
  stats_.ppeOtherTime_s += counts.otherTime_s;
}

Eigen::VectorXd CoupledSolver::nodalLoad(const StripLoads& loads, const Eigen::VectorXd& v1) {
  const int nodes = structure_->model().nodes;
  const Eigen::VectorXd fx = map_->toNodes(loads.x_N_m), fy = map_->toNodes(loads.y_N_m),
                        ft = map_->toNodes(loads.torque_Nm_m), fz = map_->toNodes(loads.axial_N_m);
  Eigen::VectorXd L = Eigen::VectorXd::Zero(kDofPerNode * nodes);
  for (int i = 0; i < nodes; ++i) {
    L(kDofPerNode * i + kX) = fx(i);
    L(kDofPerNode * i + kY) = fy(i);
    if (options_.exchangeTorque) L(kDofPerNode * i + kPhi) = ft(i);
    if (options_.exchangeAxialDrag) L(kDofPerNode * i + kZ) = fz(i);
  }
  lastFluidAxialForce_N_ = options_.exchangeAxialDrag ? fz.sum() : 0.0;
  lastFluidForce_N_ = Eigen::Vector2d(fx.sum(), fy.sum());
  lastFluidTorque_Nm_ = options_.exchangeTorque ? -ft.sum() : 0.0;
  lastFluidPower_W_ = L.dot(v1);
  return L;
}

Eigen::VectorXd CoupledSolver::fluidLoads(const Eigen::VectorXd& q0, const Eigen::VectorXd& v0,
                                          const Eigen::VectorXd& q1, const Eigen::VectorXd& v1,
                                          double h) {
  const StripKinematics kin = stripKinematics(q0, v0, q1, v1);
  StripLoads loads(map_->strips());
  const auto t0 = std::chrono::steady_clock::now();
  FluidStepCounts counts = advanceOwnedStrips(kin, h, loads);
  if (comm_->size() > 1) shareStripLoads(loads, counts);
  // Under several ranks this includes the wait for the slowest one: the run's fluid time.
  addFluidStatistics(counts, seconds(t0, std::chrono::steady_clock::now()));
  return nodalLoad(loads, v1);
}

void CoupledSolver::cutStep(double h, int cuts) {
  ++stats_.stepCuts;
  couplingStep(0.5 * h, cuts + 1);
  couplingStep(0.5 * h, cuts + 1);
}

void CoupledSolver::auditStrips() {
  // The strips' own energy, of the accepted states only (the interface iterations' trial states
  // are thrown away): their fluid kinetic energy, viscous dissipation rate and pump work.
  const int owned = static_cast<int>(owned_.size());
  std::exception_ptr failure;
  forEachStrip(owned, [&](int i) {
    try {
      const int k = owned_[static_cast<std::size_t>(i)];
      const fluid::MpsSolver& strip = *fluid_[static_cast<std::size_t>(k)];
      StripReport& r = reports_[static_cast<std::size_t>(k)];
      r.kineticEnergy_J_m = strip.kineticEnergy_J();
      r.dissipationRate_W_m = strip.viscousDissipationRate_W();
      r.pumpWork_J_m = strip.pumpWork_J();
    } catch (...) {
#pragma omp critical(annulus_coupling_failure)
      if (!failure) failure = std::current_exception();
    }
  });
  agreeOnFailure(failure, "auditing the fluid strips' energy");
  if (comm_->size() == 1) return;
  enum Field { kKinetic, kDissipation, kPump, kFields };
  RankSum sum(0, kFields, static_cast<int>(reports_.size()));
  for (const int k : owned_) {
    const StripReport& r = reports_[static_cast<std::size_t>(k)];
    sum.at(kKinetic, k) = r.kineticEnergy_J_m;
    sum.at(kDissipation, k) = r.dissipationRate_W_m;
    sum.at(kPump, k) = r.pumpWork_J_m;
  }
  sum.reduce(*comm_);
  for (std::size_t j = 0; j < reports_.size(); ++j) {
    const int k = static_cast<int>(j);
    reports_[j].kineticEnergy_J_m = sum.at(kKinetic, k);
    reports_[j].dissipationRate_W_m = sum.at(kDissipation, k);
    reports_[j].pumpWork_J_m = sum.at(kPump, k);
  }
}

void CoupledSolver::refreshStripNeighbours() {
  // Every iteration starts its strips from the saved states at the same positions, so each would
  // rebuild the same neighbour list: build it once, in the saved state, for all of them. A build
  // that fails (particles gone non-finite) is left to the strips' own step, whose failures the
  // ranks agree on (agreeOnFailure) before any of them cuts the step.
  for (const int k : owned_) {
    const std::size_t j = static_cast<std::size_t>(k);
    if (!stripsAtAccepted_) fluid_[j]->setState(accepted_[j]);
    try {
      if (fluid_[j]->refreshNeighbours()) accepted_[j] = fluid_[j]->state();
    } catch (const std::exception&) {
    }
    fluid_[j]->markIterationStart();
  }
  stripsAtAccepted_ = true;
}

Eigen::VectorXd CoupledSolver::interfaceLoad(const structure::StructureSolver::Snapshot& start,
                                             const Eigen::VectorXd& L, double h) {
  structure_->restore(start);
  structure_->setExternalNodalLoads(L);
  const auto ts = std::chrono::steady_clock::now();
  structure_->advance(h);
  stats_.structureTime_s += seconds(ts, std::chrono::steady_clock::now());
  // Every iteration starts the fluid from the state at the beginning of the step.
  // (only this rank's strips: the others' come back through the sum in fluidLoads)
  if (!stripsAtAccepted_)
    for (const int k : owned_)
      fluid_[static_cast<std::size_t>(k)]->setState(accepted_[static_cast<std::size_t>(k)]);
  stripsAtAccepted_ = false;
  return fluidLoads(start.q, start.v, structure_->positions(), structure_->velocities(), h);
}

CoupledSolver::InterfaceResult CoupledSolver::iterateInterface(
    const structure::StructureSolver::Snapshot& start, double h) {
  aitken_.reset();
  iqn_.reset();
  stats_.lastStepResiduals.clear();
  InterfaceResult res{load_, 0.0, 0};
  Eigen::VectorXd& L = res.load;
  for (; res.iterations < options_.maxIterations; ++res.iterations) {
    const Eigen::VectorXd H = interfaceLoad(start, L, h);
    // Relative to the size of the fluid load itself.
    res.residual = (H - L).norm() / std::max(H.norm(), 1e-12);
    stats_.lastStepResiduals.push_back(res.residual);
    ++stats_.iterations;
    if (res.residual <= options_.tolerance || res.iterations + 1 == options_.maxIterations) {
      L = H;
      ++res.iterations;
      break;
    }
    L = options_.accelerator == CouplingOptions::Accelerator::Aitken ? aitken_.update(L, H)
                                                                     : iqn_.update(L, H);
  }
  return res;
}

void CoupledSolver::addFluidEnergy(double h) {
  auditStrips();
  if (acceptedDissipationRate_W_m_.size() != reports_.size())
    acceptedDissipationRate_W_m_.assign(reports_.size(), 0.0);
  double kinetic = 0.0, pump = 0.0;
  for (std::size_t k = 0; k < reports_.size(); ++k) {
    const double length = map_->stations()[k].length_m();
    kinetic += reports_[k].kineticEnergy_J_m * length;
    pump += reports_[k].pumpWork_J_m * length;
    stats_.fluidDissipated_J +=
        0.5 * (acceptedDissipationRate_W_m_[k] + reports_[k].dissipationRate_W_m) * h * length;
    acceptedDissipationRate_W_m_[k] = reports_[k].dissipationRate_W_m;
  }
  stats_.fluidKinetic_J = kinetic;
  stats_.fluidPumpWork_J = pump;
}

void CoupledSolver::acceptStep(const InterfaceResult& res, double h) {
  if (res.residual > options_.tolerance) ++stats_.unconvergedSteps;
  // Accept: the fluid states of the last trial become the saved states.
  for (const int k : owned_)
    accepted_[static_cast<std::size_t>(k)] = fluid_[static_cast<std::size_t>(k)]->state();
  stripsAtAccepted_ = true;
  load_ = res.load;
  if (options_.fluidEnergyAudit) addFluidEnergy(h);
  ++stats_.steps;
  stats_.minCouplingStep_s =
      stats_.minCouplingStep_s > 0 ? std::min(stats_.minCouplingStep_s, h) : h;
  stats_.maxIterationsInStep = std::max(stats_.maxIterationsInStep, res.iterations);
  stats_.maxFinalResidual = std::max(stats_.maxFinalResidual, res.residual);
  if (stats_.residualHistory.size() < 100000) stats_.residualHistory.push_back(res.residual);
}

void CoupledSolver::couplingStep(double h, int cuts) {
  const structure::StructureSolver::Snapshot start = structure_->snapshot();
  const bool mayCut = cuts < options_.maxStepCuts;
  refreshStripNeighbours();
  InterfaceResult res;
  try {
    res = iterateInterface(start, h);
  } catch (const std::runtime_error&) {
    // The structure's Newton or a strip failed (identically on every rank: the structure is
    // solved on all, strip failures are agreed): undo the step and take it in two halves.
    if (!mayCut) throw;
    structure_->restore(start);
    cutStep(h, cuts);
    return;
  }
  if (!(res.residual <= options_.cutResidualFactor * options_.tolerance) && mayCut) {
    structure_->restore(start);
    cutStep(h, cuts);
    return;
  }
  acceptStep(res, h);
}

void CoupledSolver::advance(double dt_s) {
  if (accepted_.empty()) {
    accepted_.resize(fluid_.size());  // a strip of another rank keeps an empty state here
    for (const int k : owned_)
      accepted_[static_cast<std::size_t>(k)] = fluid_[static_cast<std::size_t>(k)]->state();
    stripsAtAccepted_ = true;
  }
  if (!(dt_s > 0.0)) return;
  const double tEnd = structure_->time_s() + dt_s;
  // Equal coupling steps of at most h_ (an output interval is never ended by a sliver of a step:
  // the fluid's pressure would spike on it, see fluidLoads).
  const long long steps =
      std::max<long long>(1, static_cast<long long>(std::ceil(dt_s / h_ - 1e-9)));
  const double h = dt_s / static_cast<double>(steps);
  for (long long k = 0; k < steps; ++k) {
    if (cancelledEverywhere()) throw std::runtime_error("cancelled");
    couplingStep(k + 1 == steps ? tEnd - structure_->time_s() : h);
  }
}

}  // namespace annulus::coupling
