#pragma once
// The calibration pipeline (`annulus calibrate`): design of experiments over the operating-point
// inputs, runs through a RunBackend (cached by scenario hash, so a killed calibration resumes),
// adaptive points where the GP is least sure, GP fit per output, cross-validated accuracy, and the
// model artifact's content.
#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "annulus/rom/backend.hpp"
#include "annulus/rom/model.hpp"

namespace annulus::rom {

struct InputRange {
  double lo = 0.0;
  double hi = 0.0;          // lo == hi: the input is fixed
  bool logSpacing = false;  // sample log-uniformly (for inputs spanning decades, e.g. viscosity)
};

// A level above the first of a multi-fidelity calibration (config `levels:`, the first entry is
// the coarse level that the rest of the config describes). Its runs are the coarse design's
// operating points through another backend or preset, so they are cached apart (cacheDir).
struct FidelityLevelConfig {
  std::string name;
  std::string backend;
  std::string preset;             // provenance; default: the backend's fidelity preset
  std::string solverLabel;        // provenance; default: the backend's name
  std::string design = "nested";  // nested: a maximin subset of the finished coarse runs
  int runs = 0;
  std::uint64_t seed = 1;  // of the subset's first point; default: the design seed
  std::string cacheDir;    // default: the coarse cache directory + "-" + name
};

struct CalibrationConfig {
  std::string name;
  std::string version = "0.1.0";
  std::string description;
  std::string scenarioPath;
  Scenario baseScenario;
  std::string backend = "analytic";
  std::string solverLabel;  // provenance label; defaults to the backend's name
  std::string resolutionPreset = "default";
  std::string designMethod = "maximin_lhs";  // maximin_lhs | sobol
  int initialRuns = 40;
  int adaptiveRuns = 0;
  int adaptiveBatch =
      4;  // points chosen per adaptive round (fixed, so results do not depend on --jobs)
  std::uint64_t seed = 1;
  int candidates = 1024;           // Sobol candidates scored in each adaptive round
  std::vector<InputRange> ranges;  // operatingPointFields() order
  GpFitOptions gp;
  int cvFolds = 5;
  ResonanceSettings resonance;
  int modes = 10;
  ModalRomOptions modal;
  std::string cacheDir;  // empty: "<out>.cache"
  // Multi-fidelity (`levels:`): the coarse level's name (its backend and preset are backend and
  // resolutionPreset above) and the finer levels, coarsest first. Empty: a single-level model.
  std::string coarseLevelName;
  std::vector<FidelityLevelConfig> levels;
};

// Reads the YAML config (see tests/fixtures/analytic-calibration.yaml); `scenario:` is relative to
// the config file. InputError names every bad key (unknown keys get a did-you-mean).
CalibrationConfig loadCalibrationConfig(const std::string& path);

// Finished runs on disk, one JSON file per scenario hash; writes are atomic (temp + rename).
class RunCache {
 public:
  // create: make the directory now (a calibration about to run); false reads only (`--status`).
  explicit RunCache(std::string dir, bool create = true);
  std::optional<RunResult> get(const std::string& scenarioHash) const;
  void put(const std::string& scenarioHash, const RunResult& r) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

// Executes runs; `onDone(i, result)` is called serially (never concurrently) as each finishes.
class Executor {
 public:
  virtual ~Executor() = default;
  virtual void execute(const std::vector<Scenario>& runs,
                       const std::function<void(std::size_t, const RunResult&)>& onDone) = 0;
};

// Where the local runs keep their checkpoints: run i in dir/<scenario hash of run i>/ (the run
// cache's key), written at most every wall_s of wall time (0: no checkpoints); a run that finds
// its checkpoint there continues from it. Notes (a run resumed, a checkpoint refused) go to log.
struct LocalCheckpoints {
  std::string dir;
  double wall_s = 0.0;
  std::ostream* log = nullptr;
};

// The directory of `cacheDir`'s runs in progress (LocalCheckpoints::dir): cacheDir/partial.
std::string partialRunsDir(const std::string& cacheDir);

// A pool of `jobs` threads in this process, each calling the backend.
class LocalExecutor final : public Executor {
 public:
  LocalExecutor(const RunBackend& backend, int jobs, LocalCheckpoints checkpoints = {})
      : backend_(backend), jobs_(jobs < 1 ? 1 : jobs), checkpoints_(std::move(checkpoints)) {}
  void execute(const std::vector<Scenario>& runs,
               const std::function<void(std::size_t, const RunResult&)>& onDone) override;

 private:
  RunControl control(const Scenario& run, std::mutex& logMutex) const;
  const RunBackend& backend_;
  int jobs_;
  LocalCheckpoints checkpoints_;
};

// A run made outside this calibration (a recomputation job, `annulus simulate`), fed back as a
// training sample (`annulus calibrate --add-runs`).
struct AddedRun {
  OperatingPoint point;
  RunResult result;
  std::string source;  // file it came from
};

// Reads a summary.json (a file, or a recomputation's summary_json text) as a training sample for
// `c` run through `backend`: InputError naming `source` when it is not the same physics at the
// same resolution on the same well (RunBackend::incompatibility) or lies outside the config's
// ranges.
AddedRun addedRunFromSummary(const std::string& summaryJson, const std::string& source,
                             const CalibrationConfig& c, const RunBackend& backend);

// Where a (long, resumable) calibration stands, from its cache alone; nothing is run. The initial
// design in order, then the adaptive points chosen so far (recorded rounds; the others depend on
// fits still to come and are only counted): each point, its scenario hash and its cached result
// if any; plus the other runs in the cache (added, or from another design).
struct PlannedRun {
  OperatingPoint point;
  std::string scenarioHash;
  std::optional<RunResult> result;  // absent: not run yet; result->failure non-empty: failed
};
struct CalibrationPlan {
  std::vector<PlannedRun> initial;
  // The adaptive points already chosen (the rounds recorded in the cache's adaptive-rounds/ that a
  // resumed calibration would take), in order; the rest of adaptiveRuns are still to be chosen.
  std::vector<PlannedRun> adaptive;
  int adaptiveRuns = 0;     // to come after the initial design (config)
  int otherCachedRuns = 0;  // cache entries not in the initial design
  std::string cacheDir;
};
CalibrationPlan calibrationPlan(const CalibrationConfig& c, const std::string& cacheDir);

struct CalibrationOptions {
  int jobs = 1;
  std::string cacheDir;              // overrides the config's
  std::ostream* progress = nullptr;  // progress lines with ETA (stderr in the CLI)
  Executor* executor = nullptr;      // null: a LocalExecutor with `jobs` threads
  std::vector<AddedRun> addedRuns;   // joined to the design before the adaptive rounds
  // The local executor's runs checkpoint at most this often (wall s) under the cache's partial/
  // and continue from there when the calibration is started again; 0: no checkpoints.
  double checkpointWall_s = 0.0;
};

struct CalibrationStats {
  int runs = 0;
  int failedRuns = 0;  // of runs: failed, left out of the fit
  int addedRuns = 0;
  int cachedRuns = 0;
  int executedRuns = 0;
  double wallTime_s = 0.0;
};

// Maps unit-cube points (rows) to operating points over the config's ranges.
std::vector<OperatingPoint> mapDesign(const Eigen::MatrixXd& unit, const CalibrationConfig& c);

// Fits the surrogate to given runs (features, normalisation, hyperparameters, CV) and fills the
// artifact content; provenance and names are taken from the config.
ModelData fitSurrogate(const CalibrationConfig& c, const std::vector<OperatingPoint>& inputs,
                       const std::vector<RunResult>& results);

// The whole pipeline. The returned data is ready for Model(data).saveFile(out).
ModelData calibrate(const CalibrationConfig& c, const RunBackend& backend,
                    const CalibrationOptions& options, CalibrationStats* stats = nullptr);

// Cross-validation of one GP output with fixed hyperparameters, in the output's units:
// predictions yhat +/- std against observed y.
CvMetrics cvMetrics(const Eigen::VectorXd& observed, const Eigen::VectorXd& predicted,
                    const Eigen::VectorXd& predictedStd);
// k-fold CV (seeded fold assignment): fills held-out mean and std in normalised target units.
void kFoldPredictions(const Eigen::MatrixXd& X, const Eigen::VectorXd& t,
                      const GpHyperparameters& h, int folds, std::uint64_t seed,
                      Eigen::VectorXd& mean, Eigen::VectorXd& std);

}  // namespace annulus::rom
