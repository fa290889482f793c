#pragma once
// Run backends: what produces one training run of the calibration. A backend maps a scenario to
// the summary quantities of docs/interfaces.md `summary.json`: the two-way coupled solver
// ("coupled"), the drill-string dynamics with the fluid as added mass ("structure"), or closed-form
// functions for tests ("analytic"); makeRunBackend makes each by name.
#include <functional>
#include <memory>
#include <string>

#include "annulus/scenario/scenario.hpp"

namespace annulus::coupling {
class StripComm;
}

namespace annulus::rom {

struct RunResult {
  double frictionTorque_Nm = 0.0;  // mean over the averaging window
  double driveTorque_Nm = 0.0;
  double deviationAngle_deg =
      0.0;  // from the downward vertical, positive to the right looking downhole
  double contactForce_N = 0.0;  // mean total normal contact force
  double sfed_J_per_m = 0.0;
  double tree_J = 0.0;
  double tree_J_per_m = 0.0;
  double wallTime_s = 0.0;
  // Non-empty: the run failed (why); its figures are meaningless. The calibration caches such a
  // run as failed (a resume does not repeat it), leaves it out of the fit and names it in the
  // model's provenance (failed_runs).
  std::string failure;
};

// The run's figures as JSON (keys with units, as in the run cache and `annulus run-backend`), and
// back; runResultFromJson throws InputError naming a missing or non-numeric key.
std::string runResultToJson(const RunResult& r);
RunResult runResultFromJson(const std::string& text, const std::string& where);

// How one run may keep its work on disk, so that a run cut short (the process killed, the machine
// restarted) continues where it was: the checkpointing of `annulus simulate` (docs/checkpoints.md)
// in workDir, at most every checkpointWall_s of wall time. Empty workDir: nothing on disk.
struct RunControl {
  std::string workDir;
  double checkpointWall_s = 0.0;
  // A run that found a checkpoint of its own in workDir and continues from it: the fraction of
  // the run done and the simulated time there.
  std::function<void(double fraction, double time_s)> resumed;
  // A checkpoint in workDir that cannot be continued (another engine build, another scenario):
  // why; the run then starts afresh.
  std::function<void(const std::string& why)> refused;
};

class RunBackend {
 public:
  virtual ~RunBackend() = default;
  virtual std::string name() const = 0;
  virtual std::string version() const = 0;
  // Must be safe to call concurrently from several threads.
  virtual RunResult run(const Scenario& s) const = 0;
  // The same run, checkpointed into control.workDir and continued from a checkpoint found there
  // (the figures are those of the uninterrupted run, bit for bit); workDir is removed once the
  // run has finished. Backends with nothing worth checkpointing ignore control.
  virtual RunResult run(const Scenario& s, const RunControl& control) const {
    (void)control;
    return run(s);
  }
  // For runs made elsewhere (a recomputation job's or `annulus simulate`'s summary.json): "" when
  // the summary is what run(requested) would have computed (same scenario after the backend's
  // resolution preset, same fluid model), else the reason it is not.
  virtual std::string incompatibility(const Scenario& requested,
                                      const std::string& summaryJson) const;
};

// summary.json (docs/interfaces.md) is read here only. The run figures (the means over the
// averaging window); InputError naming `where` and the key when one is missing.
RunResult runResultFromSummary(const std::string& summaryJson, const std::string& where);

// Which run a summary.json records: its scenario_hash and solver.fluid_model text, each empty
// when absent. InputError naming `where` when the text is no JSON object.
struct SummaryIdentity {
  std::string scenarioHash;
  std::string fluidModel;
};
SummaryIdentity summaryIdentity(const std::string& summaryJson, const std::string& where);

// The run figures and those a sweep tabulates beside them, NaN where the run has none (a dry run
// has no coupling iterations).
struct SummaryFigures {
  RunResult run;
  double lateralDisplacementMean_m = 0.0;
  double kineticEnergyMax_J = 0.0;
  double couplingMeanIterationsPerStep = 0.0;
};
SummaryFigures summaryFigures(const std::string& summaryJson, const std::string& where);

// TEST BACKEND, NOT PHYSICS: the soft-string baseline (features.hpp) with simple closed-form fluid
// corrections, so that the calibration pipeline, the GP and the artifact can be exercised before
// the coupled solver exists. Corrections:
//  - hydrodynamic lift: the fluid film carries the fraction phi = S / (S + 0.05) of the lateral
//    weight (journal-bearing load capacity grows with the Sommerfeld number S);
//  - axial flow: the normal force is scaled by 1 - 0.3 V / (V + 1 m/s) (V annular mean velocity);
//  - deviation: atan(mu) (1 - phi) - 60 deg phi (the film's attitude angle pushes the string left);
//  - drive torque adds the Taylor-Couette viscous torque 4 pi rho nu omega R2^2 R1^2 / (R1^2 -
//  R2^2) L
//    (docs/physics.md sec. 7) and the seal torque.
// "analytic:fine" (fine = true) stands in for a finer resolution of the same physics, to test a
// multi-fidelity calibration in seconds: the lifted share of the normal force 3 % larger per unit
// lift fraction (friction, contact and the energies follow) and the deviation 0.75 of the coarse
// one plus 3 deg per unit lift fraction, a smooth map of the coarse figures.
class AnalyticBackend final : public RunBackend {
 public:
  explicit AnalyticBackend(bool fine = false) : fine_(fine) {}
  std::string name() const override {
    return fine_ ? "analytic-soft-string-fine" : "analytic-soft-string";
  }
  std::string version() const override { return "1"; }
  RunResult run(const Scenario& s) const override;

 private:
  bool fine_ = false;
};

// "analytic" -> AnalyticBackend, "analytic:fine" -> AnalyticBackend(true); else InputError.
// With `comm` (the MPI ranks of `annulus run-backend` under srun or mpirun, all calling run()
// with the same scenario), the coupled backend's runs share their fluid strips over the ranks
// (annulus/coupling/strip_comm.hpp), with the figures of one process; the other backends
// compute the whole run on every rank. Such a backend is not for concurrent calls.
std::unique_ptr<RunBackend> makeRunBackend(const std::string& name,
                                           std::shared_ptr<coupling::StripComm> comm = nullptr);

}  // namespace annulus::rom
