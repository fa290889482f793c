// The run loop shared by `annulus simulate`, recomputation jobs and calibration: the solvers,
// one output sample per interval (timeseries.csv, window statistics), checkpoints, progress, and
// at the end the files and summary.json.
#include "annulus/run/simulation.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "annulus/core/binary_io.hpp"
#include "annulus/core/error.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/io/particle_vtu.hpp"
#include "annulus/run/checkpoint.hpp"
#include "annulus/run/physics_from_scenario.hpp"
#include "run/output_writers.hpp"
#include "run/run_state.hpp"
#include "run/summary.hpp"

namespace annulus {

using namespace annulus::structure;
namespace fs = std::filesystem;

// A two-way run's cost per simulated second grows while the string spins up (the fluid steps
// shrink with the wall speed), so the mean rate since the start promises too little time left.
double progressEta_s(const std::vector<double>& wallAtOutput_s, long long outputs) {
  const long long done = static_cast<long long>(wallAtOutput_s.size()) - 1;
  if (done < 1 || outputs <= done) return 0.0;
  const long long recent = std::max(1LL, done / 4);
  const double span =
      wallAtOutput_s.back() - wallAtOutput_s[static_cast<std::size_t>(done - recent)];
  return std::max(0.0, span / static_cast<double>(recent) * static_cast<double>(outputs - done));
}

namespace {

using Clock = std::chrono::steady_clock;

// One run: the solvers and the loop's schedule, built from the scenario and the options.
class Run {
 public:
  Run(const Scenario& s, const SimulationOptions& o);
  std::string execute();

 private:
  void advanceInterval();
  void sample(long long k);
  bool checkpointDue(double t_s);
  void checkpoint(double t_s);
  void resume();
  void reportProgress(long long k, const run::Sample& x, bool force);
  std::string finish();

  const Scenario& s_;
  const SimulationOptions& o_;
  const DerivedQuantities d_;
  std::shared_ptr<coupling::StripComm> comm_;
  bool twoWay_ = false, root_ = true, files_ = false;
  fs::path outDir_;
  std::unique_ptr<coupling::CoupledSolver> coupled_;
  std::unique_ptr<StructureSolver> dryOrAddedMass_;
  StructureSolver* solver_ = nullptr;
  double outDt_ = 0, h_ = 0;
  long long perOutput_ = 1, outputs_ = 0;
  run::RunState state_;
  std::unique_ptr<run::TimeseriesWriter> csv_;
  Clock::time_point wall0_, lastReport_, lastCheckpointWall_;
};

Run::Run(const Scenario& s, const SimulationOptions& o) : s_(s), o_(o), d_(derive(s)) {
#ifdef _OPENMP
  if (o.threads > 0) omp_set_num_threads(o.threads);  // this thread's parallel regions only
#endif
  twoWay_ = s.fluid.has_value() && o.coupling == FluidCoupling::TwoWay;
  // Several ranks (couplingOptions.comm): each steps its share of the strips and solves the whole
  // structure; rank 0 alone writes the files and reports progress, except the VTU snapshots,
  // which each strip's owner writes.
  comm_ = o.couplingOptions.comm ? o.couplingOptions.comm : std::make_shared<coupling::StripComm>();
  root_ = comm_->rank() == 0;
  files_ = !o.outDir.empty() && root_;
  outDir_ = o.outDir;
  if ((o.checkpointInterval_s > 0 || o.checkpointWall_s > 0 || o.resume) && o.outDir.empty())
    throw InputError("checkpoint", "checkpoints and resume need an output directory");
  if (files_) fs::create_directories(outDir_);
  if (twoWay_) {
    coupling::CouplingOptions co = o.couplingOptions;
    if (!co.cancelled) co.cancelled = o.cancelled;
    co.comm = comm_;
    coupled_ = std::make_unique<coupling::CoupledSolver>(coupledModelFromScenario(s, d_),
                                                         solverOptionsFromScenario(s), co);
    solver_ = &coupled_->structure();
  } else {
    dryOrAddedMass_ = std::make_unique<StructureSolver>(structureModelFromScenario(s, d_),
                                                        solverOptionsFromScenario(s));
    solver_ = dryOrAddedMass_.get();
  }
  // Two-way: the strips' walls follow the settled pipe (CoupledSolver::settleStatic).
  state_.settled = twoWay_ ? coupled_->settleStatic() : solver_->settleStatic();
  solver_->resetEnergyAudit();
  const double endTime = s.simulation.endTime_s;
  outDt_ = s.simulation.outputInterval_s > 0 ? s.simulation.outputInterval_s : endTime / 100;
  const double nominalDt = twoWay_                       ? coupled_->couplingStep_s()
                           : s.simulation.timeStep_s > 0 ? s.simulation.timeStep_s
                                                         : solver_->defaultTimeStep_s();
  const bool explicitPath = s.simulation.integrator == Integrator::ExplicitCentralDifference;
  perOutput_ = (explicitPath || twoWay_)
                   ? 1
                   : std::max<long long>(1, std::llround(std::ceil(outDt_ / nominalDt - 1e-9)));
  h_ = outDt_ / static_cast<double>(perOutput_);
  outputs_ = std::llround(std::ceil(endTime / outDt_ - 1e-9));
  const std::size_t nodes = static_cast<std::size_t>(solver_->model().nodes);
  state_.window.profileForce_N.assign(nodes, 0.0);
  state_.window.profileAngle_deg.assign(nodes, 0.0);
  state_.window.profileCount.assign(nodes, 0);
  state_.wallAtOutput_s.reserve(static_cast<std::size_t>(outputs_) + 1);
  state_.nextCheckpoint_s = o.checkpointInterval_s;
}

void Run::advanceInterval() {
  const bool parallel = comm_->size() > 1;
  for (long long j = 0; j < perOutput_; ++j) {
    // (two-way on several ranks: the coupled solver polls it, agreed over the ranks)
    if (o_.cancelled && !(twoWay_ && parallel) && o_.cancelled())
      throw std::runtime_error("cancelled");
    if (twoWay_)
      coupled_->advance(h_);
    else
      solver_->advance(h_);
  }
}

void Run::sample(long long k) {
  const run::Sample x = run::takeSample(*solver_, coupled_.get());
  if (csv_) csv_->row(x, x.couplingIterations - state_.lastIterations, solver_->energyAudit());
  state_.lastIterations = x.couplingIterations;
  state_.history.add(x);
  if (x.t_s >= s_.simulation.averagingStart_s - 1e-12)
    state_.window.add(x, *solver_, coupled_.get(), outDt_, solver_->model().length_m());
  if (!o_.outDir.empty() && o_.vtk && twoWay_)
    for (int kk = 0; kk < coupled_->map().strips(); ++kk) {
      if (!coupled_->ownsStrip(kk)) continue;  // its owner writes it (rank 0 made the folder)
      char name[64];
      std::snprintf(name, sizeof name, "strip%02d_%06lld.vtu", kk, k);
      const fluid::MpsSolver& strip = coupled_->strip(kk);
      io::writeParticlesVtu((outDir_ / name).string(), strip.particles(),
                            strip.referenceNumberDensity());
    }
  state_.outputsDone = k;
  const auto now = Clock::now();
  state_.wallAtOutput_s.push_back(std::chrono::duration<double>(now - wall0_).count());
  reportProgress(k, x, k == outputs_);
}

bool Run::checkpointDue(double t_s) {
  double due = 0.0;
  if (o_.checkpointInterval_s > 0 && t_s >= state_.nextCheckpoint_s - 1e-12) due = 1.0;
  // Wall time: rank 0's clock decides for all (the ranks must write the same checkpoint).
  if (o_.checkpointWall_s > 0 && root_ &&
      std::chrono::duration<double>(Clock::now() - lastCheckpointWall_).count() >=
          o_.checkpointWall_s)
    due = 1.0;
  if (o_.checkpointWall_s > 0 && comm_->size() > 1) comm_->allreduceMax(&due, 1);
  return due > 0.0;
}

void Run::checkpoint(double t_s) {
  while (o_.checkpointInterval_s > 0 && state_.nextCheckpoint_s <= t_s + 1e-12)
    state_.nextCheckpoint_s += o_.checkpointInterval_s;
  ++state_.checkpointsWritten;
  if (csv_) state_.timeseriesBytes = csv_->flushedBytes();
  core::BinaryWriter w;
  state_.save(w);
  if (twoWay_)
    coupled_->save(w);
  else
    solver_->save(w);
  run::CheckpointHeader h{
      run::engineVersionString(), scenarioHash(s_),   comm_->size(), comm_->rank(),
      state_.checkpointsWritten,  state_.outputsDone, outputs_,      t_s};
  run::writeCheckpoint(outDir_, h, w.data());
  lastCheckpointWall_ = Clock::now();
}

void Run::resume() {
  // The newest index that every rank reads back whole.
  std::optional<run::Checkpoint> c = run::readNewestCheckpoint(outDir_, comm_->rank());
  double newest = c ? -static_cast<double>(c->header.index) : 1.0;
  comm_->allreduceMax(&newest, 1);
  if (newest > 0.0)
    throw InputError("--resume",
                     "no valid checkpoint in " + run::checkpointDirectory(outDir_).string());
  const long long index = static_cast<long long>(-newest);
  if (c->header.index != index) c = run::readNewestCheckpoint(outDir_, comm_->rank(), index);
  if (!c || c->header.index != index)
    throw std::runtime_error("checkpoint " + std::to_string(index) + " is not readable on rank " +
                             std::to_string(comm_->rank()));
  const run::CheckpointHeader& h = c->header;
  if (h.engineVersion != run::engineVersionString())
    throw InputError("--resume", "checkpoint " + c->file.string() + " was written by annulus " +
                                     h.engineVersion + ", this is " + run::engineVersionString() +
                                     ": resume with that build or start again");
  if (h.scenarioHash != scenarioHash(s_))
    throw InputError("--resume", "the scenario changed since checkpoint " + c->file.string() +
                                     " (hash " + h.scenarioHash + ", now " + scenarioHash(s_) +
                                     "): start again");
  if (h.ranks != comm_->size())
    throw InputError("--resume", "checkpoint written by " + std::to_string(h.ranks) +
                                     " MPI rank(s), resumed with " + std::to_string(comm_->size()));
  core::BinaryReader r(c->payload.data(), c->payload.size());
  state_.load(r);
  if (twoWay_)
    coupled_->load(r);
  else
    solver_->load(r);
  if (r.left() != 0) throw std::runtime_error("checkpoint " + c->file.string() + ": trailing data");
  if (root_)
    std::fprintf(stderr, "annulus: resuming from %s at t = %.6g s (%lld of %lld outputs)\n",
                 c->file.string().c_str(), h.time_s, h.outputsDone, h.outputs);
  if (o_.resumed)
    o_.resumed(static_cast<double>(h.outputsDone) / static_cast<double>(std::max(outputs_, 1LL)),
               h.time_s);
}

void Run::reportProgress(long long k, const run::Sample& x, bool force) {
  const auto now = Clock::now();
  if (!root_ || !(std::chrono::duration<double>(now - lastReport_).count() > 1.0 || force)) return;
  lastReport_ = now;
  const double elapsed = state_.wallAtOutput_s.back();
  const double frac = static_cast<double>(k) / static_cast<double>(outputs_);
  const double eta = progressEta_s(state_.wallAtOutput_s, outputs_);
  if (o_.progressToStderr) {
    std::fprintf(stderr, "\rsimulate: t = %.4f / %.3f s (%5.1f%%), wall %.1f s, ETA %.1f s", x.t_s,
                 s_.simulation.endTime_s, 100.0 * frac, elapsed, eta);
    // Where a two-way run's time goes: coupling steps and their iterations, step cuts, the
    // strips' fluid steps (a stall shows as one of these running away).
    if (twoWay_) {
      const coupling::CouplingStatistics& cs = coupled_->statistics();
      std::fprintf(
          stderr,
          "; coupling %lld steps, %.2f it/step, %lld cuts, min step %.2g s; fluid %lld steps, "
          "%.0f%% of wall",
          cs.steps,
          cs.steps ? static_cast<double>(cs.iterations) / static_cast<double>(cs.steps) : 0.0,
          cs.stepCuts, cs.minCouplingStep_s, cs.fluidSteps,
          elapsed > 0.0 ? 100.0 * cs.fluidTime_s / elapsed : 0.0);
    }
    std::fprintf(stderr, "   ");
  }
  if (o_.progress) {
    nlohmann::json partial = {{"time_s", x.t_s},
                              {"friction_torque_Nm", x.frictionTorque_Nm},
                              {"drive_torque_Nm", x.driveTorque_Nm},
                              {"deviation_angle_deg", x.deviation_deg},
                              {"contact_force_N", x.contactForce_N}};
    o_.progress(frac, elapsed, eta, partial.dump());
  }
}

std::string Run::execute() {
  if (o_.resume) resume();
  // A resumed run's wall clock continues where the checkpoint's stopped.
  wall0_ = Clock::now() - std::chrono::duration_cast<Clock::duration>(
                              std::chrono::duration<double>(state_.wallAtOutput_s.back()));
  lastReport_ = lastCheckpointWall_ = Clock::now();
  if (files_)
    csv_ = std::make_unique<run::TimeseriesWriter>(outDir_ / "timeseries.csv",
                                                   o_.resume ? state_.timeseriesBytes : 0);
  for (long long k = state_.outputsDone + 1; k <= outputs_; ++k) {
    advanceInterval();
    sample(k);
    if (k < outputs_ && checkpointDue(solver_->time_s())) checkpoint(solver_->time_s());
  }
  return finish();
}

std::string Run::finish() {
  if (o_.progressToStderr && root_) std::fprintf(stderr, "\n");
  if (csv_) csv_->flushedBytes();
  const double wall = std::chrono::duration<double>(Clock::now() - wall0_).count();
  // The mid strip's profile: its owner's bins, summed over the ranks (the others add -0.0).
  std::vector<double> midProfile;
  if (twoWay_ && !o_.outDir.empty()) {
    const int midStrip = coupled_->map().strips() / 2;
    midProfile = coupled_->ownsStrip(midStrip)
                     ? run::stripProfileSums(coupled_->strip(midStrip))
                     : std::vector<double>(3 * run::kStripProfileBins, -0.0);
    comm_->allreduceSum(midProfile.data(), static_cast<int>(midProfile.size()));
  }
  if (files_)
    run::writeFinalFiles({s_, *solver_, state_.window, state_.history, twoWay_, &midProfile},
                         outDir_);
  const nlohmann::json summary =
      run::buildSummary({s_, d_, *solver_, coupled_.get(), state_, h_, comm_->size(), wall});
  const std::string text = summary.dump(2);
  if (files_) std::ofstream((outDir_ / "summary.json").string()) << text << "\n";
  return text;
}

}  // namespace

std::string runSimulation(const Scenario& s, const SimulationOptions& o) {
  return Run(s, o).execute();
}

}  // namespace annulus
