#pragma once
// One full run of a scenario, as `annulus simulate`, recomputation jobs and calibration use it:
// the drill-string dynamics, two-way coupled to MPS annulus strips when the scenario has a fluid
// block, with the docs/interfaces.md summary (returned as JSON text) and, when asked, the files
// (timeseries.csv, contact_profile.csv, SVG plots, VTU snapshots of the strips).
#include <functional>
#include <string>
#include <vector>

#include "annulus/coupling/coupled_solver.hpp"
#include "annulus/coupling/fidelity.hpp"
#include "annulus/scenario/scenario.hpp"

namespace annulus {

// Overrides the resolution keys of the scenario (elements, particle spacing, strips, simulated
// time) by preset; AsGiven leaves it unchanged.
Scenario applyFidelity(Scenario s, Fidelity f);

struct SimulationOptions {
  std::string outDir;  // empty: write no files
  bool vtk = false;    // VTU snapshots of every strip at each output interval
  FluidCoupling coupling = FluidCoupling::TwoWay;
  coupling::CouplingOptions couplingOptions;
  bool progressToStderr = false;
  // OpenMP threads of this run (strips, particles); 0 = the OpenMP default. Set for the calling
  // thread only, so a server can keep a core for its prediction traffic.
  int threads = 0;
  // Polled every solver step and every coupling step; a true answer ends the run with
  // std::runtime_error("cancelled").
  std::function<bool()> cancelled;
  // Called about once a second: fraction done, elapsed and estimated remaining wall time, and
  // the latest partial figures as JSON.
  std::function<void(double fraction, double elapsed_s, double eta_s, const std::string& partial)>
      progress;
  // Checkpoints into outDir/checkpoint/ (docs/checkpoints.md) at the end of an output interval,
  // once checkpointInterval_s of simulated time or checkpointWall_s of wall time has passed since
  // the last one (0: never); the last two are kept.
  double checkpointInterval_s = 0.0;
  double checkpointWall_s = 0.0;
  // Continue from the newest valid checkpoint in outDir/checkpoint/ (InputError when there is
  // none, or it was written by another engine version or for another scenario): the figures
  // are those of the uninterrupted run, bit for bit.
  bool resume = false;
  // Called once a resumed run has read its checkpoint: the fraction done and the simulated time.
  std::function<void(double fraction, double time_s)> resumed;
};

// Runs the scenario; returns summary.json's text. Throws InputError for an invalid scenario.
std::string runSimulation(const Scenario& s, const SimulationOptions& o);

// The progress line's ETA (s): wallAtOutput_s[k] is the wall time at the end of output interval
// k (index 0 the start, so k intervals are done when it holds k + 1 values), of outputs in all.
// The rate is that of the last quarter of the intervals done (at least one), not the mean since
// the start: a two-way run's cost per simulated second grows while the string spins up.
double progressEta_s(const std::vector<double>& wallAtOutput_s, long long outputs);

}  // namespace annulus
