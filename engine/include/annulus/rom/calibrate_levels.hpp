#pragma once
// Multi-fidelity calibration (config `levels:`): the coarse level is today's calibration
// (calibrate.hpp); the fine level repeats a maximin subset of the finished coarse runs through its
// own backend (cached in its own directory, so a killed calibration resumes), and a co-kriging per
// output (cokriging.hpp) learns the fine level from them and the coarse GP.
#include <Eigen/Dense>
#include <cstdint>
#include <string>
#include <vector>

#include "annulus/rom/calibrate.hpp"

namespace annulus::rom {

// `count` row indices of `points` (rows in the unit cube) chosen to maximise the minimum pairwise
// distance: a seeded first point, greedy farthest-point additions, then exchanges of a chosen for
// an unchosen point while that raises the minimum distance. `keep`: indices chosen already (a
// design grown later keeps its runs), never exchanged. Sorted ascending; deterministic.
std::vector<std::size_t> nestedMaximinSubset(const Eigen::MatrixXd& points, int count,
                                             std::uint64_t seed,
                                             const std::vector<std::size_t>& keep = {});

// The unit-cube coordinates of operating points over the config's varying ranges (mapDesign's
// inverse; log-spaced inputs in log).
Eigen::MatrixXd unitCoordinates(const std::vector<OperatingPoint>& points,
                                const CalibrationConfig& c);

// The fine level's cache directory: the level's cache_dir, else the coarse one + "-" + name.
std::string fineCacheDir(const CalibrationConfig& c, const std::string& coarseCacheDir);

// Where the fine level stands, from its cache alone (`annulus calibrate --status`). The design is
// the recorded one (design.json in the fine cache); before it is recorded, the subset the finished
// coarse runs give now when the coarse level is complete, else empty (chosen when it is).
struct FineLevelPlan {
  std::string name, backend, cacheDir;
  int runs = 0;                 // config
  bool designRecorded = false;  // design.json exists and is nested in the coarse runs
  std::vector<PlannedRun> planned;
};
FineLevelPlan fineLevelPlan(const CalibrationConfig& c, const CalibrationPlan& coarse);

struct FineLevelStats {
  int runs = 0, cachedRuns = 0, executedRuns = 0, failedRuns = 0;
};

// Fits the fine level of `coarse` (fitSurrogate's output for the coarse runs) to the fine runs.
FineLevel fitFineLevel(const CalibrationConfig& c, const ModelData& coarse,
                       const std::vector<OperatingPoint>& inputs,
                       const std::vector<RunResult>& results);

// The two-level pipeline: calibrate() for the coarse level with coarseBackend, then the fine
// level's design, runs (fineExecutor, or a LocalExecutor of `jobs` threads on fineBackend) and fit.
ModelData calibrateLevels(const CalibrationConfig& c, const RunBackend& coarseBackend,
                          const RunBackend& fineBackend, const CalibrationOptions& options,
                          Executor* fineExecutor = nullptr, CalibrationStats* stats = nullptr,
                          FineLevelStats* fineStats = nullptr);

}  // namespace annulus::rom
