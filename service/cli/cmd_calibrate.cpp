// `annulus calibrate CONFIG.yaml --out MODEL.json [--executor local|slurm] [--jobs N] [--cache-dir
// DIR] [--add-runs PATH]...`: design of experiments, runs (cached by scenario hash: a killed
// calibration resumes; a local run cut short continues from its checkpoint), adaptive points, GP
// fit, cross-validated accuracy; writes the model artifact. With
// --executor slurm the runs are a Slurm job array (`annulus run-backend` per task) in --slurm-dir,
// each on --slurm-tasks K MPI tasks (srun) when the backend is the coupled solver;
// --add-runs feeds back summary.json files (recomputation results, `annulus simulate` runs) as
// samples.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>

#include "annulus/core/error.hpp"
#include "annulus/rom/calibrate.hpp"
#include "annulus/rom/calibrate_levels.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/run/checkpoint.hpp"
#include "cli/command.hpp"
#include "jobs/slurm.hpp"

namespace annulus::cli {
namespace {

const char* runStatus(const rom::PlannedRun& r) {
  return !r.result ? "to_run" : r.result->failure.empty() ? "done" : "failed";
}

// A run still to make with a checkpoint in the cache's partial/ (running now, or cut short: a
// calibration started again continues it from there): how far it got.
std::optional<run::CheckpointHeader> partialRun(const std::string& cacheDir,
                                                const rom::PlannedRun& r) {
  if (r.result) return std::nullopt;
  return run::newestCheckpointHeader(std::filesystem::path(rom::partialRunsDir(cacheDir)) /
                                     r.scenarioHash);
}

double fractionDone(const run::CheckpointHeader& h) {
  return h.outputs > 0 ? static_cast<double>(h.outputsDone) / static_cast<double>(h.outputs) : 0.0;
}

// The JSON status's record of a checkpointed run still to finish.
void addCheckpoint(nlohmann::json& j, const std::string& cacheDir, const rom::PlannedRun& r) {
  if (const auto h = partialRun(cacheDir, r))
    j["checkpoint"] = {{"fraction_done", fractionDone(*h)}, {"time_s", h->time_s}};
}

// The table's lines for the runs of `runs` with a checkpoint (running, or cut short).
void printCheckpoints(const std::string& level, const std::string& cacheDir,
                      const std::vector<const rom::PlannedRun*>& runs) {
  for (const rom::PlannedRun* r : runs)
    if (const auto h = partialRun(cacheDir, *r))
      std::printf(
          "%s run %s: checkpoint at %.0f %% (t = %.4g s); if the calibration is not running, it "
          "continues from there when started again\n",
          level.c_str(), r->scenarioHash.substr(0, 12).c_str(), 100.0 * fractionDone(*h),
          h->time_s);
}

// The fine level's part of --status: its design (recorded, or what the finished coarse runs give
// now) and each run's state, from the fine cache.
nlohmann::json fineStatusJson(const rom::FineLevelPlan& f) {
  nlohmann::json runs = nlohmann::json::array();
  int done = 0, failed = 0;
  for (const auto& r : f.planned) {
    nlohmann::json inputs;
    for (const auto& field : rom::operatingPointFields())
      inputs[field.key] = r.point.*(field.member);
    nlohmann::json j = {
        {"scenario_hash", r.scenarioHash}, {"status", runStatus(r)}, {"inputs", inputs}};
    if (r.result && r.result->failure.empty())
      j["result"] = nlohmann::json::parse(rom::runResultToJson(*r.result));
    else if (r.result)
      j["failure"] = r.result->failure;
    addCheckpoint(j, f.cacheDir, r);
    if (r.result) ++(r.result->failure.empty() ? done : failed);
    runs.push_back(j);
  }
  return {{"name", f.name},
          {"backend", f.backend},
          {"cache_dir", f.cacheDir},
          {"runs", f.runs},
          {"design", f.designRecorded    ? "recorded"
                     : f.planned.empty() ? "to_choose"
                                         : "planned"},
          {"done", done},
          {"failed", failed},
          {"to_run", f.runs - done - failed},
          {"planned_runs", runs}};
}

void printFineStatus(const rom::FineLevelPlan& f) {
  const nlohmann::json j = fineStatusJson(f);
  std::printf(
      "level '%s': backend %s, cache %s: %d runs nested in the coarse design (%s), %d done, %d "
      "failed, %d to run\n",
      f.name.c_str(), f.backend.c_str(), f.cacheDir.c_str(), f.runs,
      j["design"].get<std::string>().c_str(), j["done"].get<int>(), j["failed"].get<int>(),
      j["to_run"].get<int>());
  if (!f.planned.empty()) {
    std::printf("level,scenario_hash,status");
    for (const auto& field : rom::operatingPointFields()) std::printf(",%s", field.key);
    std::printf(",friction_torque_Nm,deviation_angle_deg,contact_force_N,wall_time_s\n");
  }
  for (const auto& r : f.planned) {
    std::printf("%s,%s,%s", f.name.c_str(), r.scenarioHash.substr(0, 12).c_str(), runStatus(r));
    for (const auto& field : rom::operatingPointFields())
      std::printf(",%.6g", r.point.*(field.member));
    if (r.result && r.result->failure.empty())
      std::printf(",%.4f,%.3f,%.2f,%.1f", r.result->frictionTorque_Nm, r.result->deviationAngle_deg,
                  r.result->contactForce_N, r.result->wallTime_s);
    else
      std::printf(",,,,");
    std::printf("\n");
  }
  std::vector<const rom::PlannedRun*> all;
  for (const auto& r : f.planned) all.push_back(&r);
  printCheckpoints(f.name, f.cacheDir, all);
}

// What a calibration's cache holds of its plan, counted.
struct PlanCounts {
  int done = 0, failed = 0, missing = 0;
  int adaptiveDone = 0, adaptiveFailed = 0, adaptiveToRun = 0, toChoose = 0;
  int finished = 0, left = 0;
  double mean_s = 0.0, etaCore_s = 0.0;  // mean wall time of a finished run; of the runs left
};

PlanCounts countPlan(const rom::CalibrationConfig& config, const rom::CalibrationPlan& plan) {
  PlanCounts n;
  double wall = 0.0;
  for (const auto& r : plan.initial)
    if (r.result) {
      (r.result->failure.empty() ? n.done : n.failed) += 1;
      wall += r.result->wallTime_s;
    }
  n.missing = static_cast<int>(plan.initial.size()) - n.done - n.failed;
  for (const auto& r : plan.adaptive)
    if (r.result) {
      (r.result->failure.empty() ? n.adaptiveDone : n.adaptiveFailed) += 1;
      wall += r.result->wallTime_s;
    }
  n.adaptiveToRun = static_cast<int>(plan.adaptive.size()) - n.adaptiveDone - n.adaptiveFailed;
  n.toChoose = config.adaptiveRuns - static_cast<int>(plan.adaptive.size());
  n.finished = n.done + n.failed + n.adaptiveDone + n.adaptiveFailed;
  n.mean_s = n.finished > 0 ? wall / n.finished : 0.0;
  n.left = n.missing + n.adaptiveToRun + n.toChoose;
  n.etaCore_s = n.mean_s * n.left;
  return n;
}

// Initial design first, then the adaptive points chosen so far, numbered on.
std::vector<const rom::PlannedRun*> planRuns(const rom::CalibrationPlan& plan) {
  std::vector<const rom::PlannedRun*> all;
  for (const auto& r : plan.initial) all.push_back(&r);
  for (const auto& r : plan.adaptive) all.push_back(&r);
  return all;
}

nlohmann::json planRunsJson(const rom::CalibrationPlan& plan) {
  const std::vector<const rom::PlannedRun*> all = planRuns(plan);
  nlohmann::json runs = nlohmann::json::array();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& r = *all[i];
    nlohmann::json inputs;
    for (const auto& f : rom::operatingPointFields()) inputs[f.key] = r.point.*(f.member);
    nlohmann::json j = {{"index", i + 1},
                        {"scenario_hash", r.scenarioHash},
                        {"status", runStatus(r)},
                        {"design", i < plan.initial.size() ? "initial" : "adaptive"},
                        {"inputs", inputs}};
    if (r.result && r.result->failure.empty())
      j["result"] = nlohmann::json::parse(rom::runResultToJson(*r.result));
    else if (r.result)
      j["failure"] = r.result->failure;
    addCheckpoint(j, plan.cacheDir, r);
    runs.push_back(j);
  }
  return runs;
}

void printStatusJson(const rom::CalibrationConfig& config, const rom::CalibrationPlan& plan,
                     const std::optional<rom::FineLevelPlan>& fine, int jobs) {
  const PlanCounts n = countPlan(config, plan);
  nlohmann::json out = nlohmann::json{{"name", config.name},
                                      {"backend", config.backend},
                                      {"cache_dir", plan.cacheDir},
                                      {"initial_runs", plan.initial.size()},
                                      {"done", n.done},
                                      {"failed", n.failed},
                                      {"to_run", n.missing},
                                      {"adaptive_runs", config.adaptiveRuns},
                                      {"adaptive_chosen", plan.adaptive.size()},
                                      {"adaptive_done", n.adaptiveDone},
                                      {"adaptive_failed", n.adaptiveFailed},
                                      {"adaptive_to_run", n.adaptiveToRun},
                                      {"adaptive_to_choose", n.toChoose},
                                      {"other_cached_runs", plan.otherCachedRuns},
                                      {"mean_run_wall_time_s", n.mean_s},
                                      {"remaining_wall_time_estimate_s", n.etaCore_s / jobs},
                                      {"jobs", jobs},
                                      {"runs", planRunsJson(plan)}};
  if (fine)
    out["levels"] = nlohmann::json::array(
        {{{"name", config.coarseLevelName}, {"backend", config.backend}}, fineStatusJson(*fine)});
  std::cout << out.dump(2) << "\n";
}

void printStatusTable(const rom::CalibrationConfig& config, const rom::CalibrationPlan& plan,
                      const std::optional<rom::FineLevelPlan>& fine, int jobs) {
  const PlanCounts n = countPlan(config, plan);
  const auto& fields = rom::operatingPointFields();
  std::printf("calibration '%s': backend %s, cache %s\n", config.name.c_str(),
              config.backend.c_str(), plan.cacheDir.c_str());
  std::printf(
      "initial design: %zu runs (%s), %d done, %d failed, %d to run; then %d adaptive: %zu chosen "
      "(%d done, "
      "%d failed, %d to run), %d still to choose; %d other cached runs\n",
      plan.initial.size(), config.designMethod.c_str(), n.done, n.failed, n.missing,
      config.adaptiveRuns, plan.adaptive.size(), n.adaptiveDone, n.adaptiveFailed, n.adaptiveToRun,
      n.toChoose, plan.otherCachedRuns);
  if (n.finished > 0)
    std::printf(
        "mean wall time of a finished run %.0f s: the %d runs left take about %.1f h with --jobs "
        "%d\n",
        n.mean_s, n.left, n.etaCore_s / jobs / 3600.0, jobs);
  std::printf("index,scenario_hash,status");
  for (const auto& f : fields) std::printf(",%s", f.key);
  std::printf(",friction_torque_Nm,deviation_angle_deg,contact_force_N,wall_time_s,design\n");
  const std::vector<const rom::PlannedRun*> all = planRuns(plan);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const auto& r = *all[i];
    std::printf("%zu,%s,%s", i + 1, r.scenarioHash.substr(0, 12).c_str(), runStatus(r));
    for (const auto& f : fields) std::printf(",%.6g", r.point.*(f.member));
    if (r.result && r.result->failure.empty())
      std::printf(",%.4f,%.3f,%.2f,%.1f", r.result->frictionTorque_Nm, r.result->deviationAngle_deg,
                  r.result->contactForce_N, r.result->wallTime_s);
    else
      std::printf(",,,,");
    std::printf(",%s\n", i < plan.initial.size() ? "initial" : "adaptive");
  }
  printCheckpoints(config.coarseLevelName.empty() ? "coarse" : config.coarseLevelName,
                   plan.cacheDir, all);
  if (fine) printFineStatus(*fine);
}

// --status: where a calibration stands, from its cache; runs nothing.
int status(const Args& args, const std::string& configPath) {
  const rom::CalibrationConfig config = rom::loadCalibrationConfig(configPath);
  const std::string cacheDir =
      args.value("cache-dir")
          .value_or(config.cacheDir.empty() ? args.value("out").value_or("") + ".cache"
                                            : config.cacheDir);
  const rom::CalibrationPlan plan = rom::calibrationPlan(config, cacheDir);
  const int jobs = parseJobs(args);
  std::optional<rom::FineLevelPlan> fine;
  if (!config.levels.empty()) fine = rom::fineLevelPlan(config, plan);
  if (args.has("json"))
    printStatusJson(config, plan, fine, jobs);
  else
    printStatusTable(config, plan, fine, jobs);
  return kExitOk;
}

// Feedback: summary.json files, or directories searched for them (--add-runs).
std::vector<rom::AddedRun> addedRuns(const Args& args, const rom::CalibrationConfig& config,
                                     const rom::RunBackend& backend) {
  namespace fs = std::filesystem;
  std::vector<rom::AddedRun> added;
  for (const std::string& path : args.values("add-runs")) {
    std::vector<fs::path> files;
    if (fs::is_directory(path)) {
      for (const auto& e : fs::recursive_directory_iterator(path))
        if (e.is_regular_file() && e.path().extension() == ".json") files.push_back(e.path());
      std::sort(files.begin(), files.end());
      if (files.empty()) throw InputError("--add-runs", "'" + path + "' holds no .json files");
    } else if (fs::is_regular_file(path)) {
      files.push_back(path);
    } else {
      throw InputError("--add-runs", "'" + path + "' is neither a file nor a directory");
    }
    for (const auto& f : files) {
      std::ifstream in(f);
      std::ostringstream text;
      text << in.rdbuf();
      added.push_back(rom::addedRunFromSummary(text.str(), f.string(), config, backend));
    }
  }
  return added;
}

// --slurm-tasks K: the MPI tasks of each Slurm run, an integer in [1, kMaxCalibrationTasks], only
// with --executor slurm; above 1 only for a coupled backend (its ranks share the fluid strips).
int slurmTasksFlag(const Args& args, const std::string& executor,
                   const std::vector<std::string>& backends) {
  const auto v = args.number("slurm-tasks", 1, jobs::kMaxCalibrationTasks);
  if (!v) return 1;
  const int k = static_cast<int>(*v);
  if (static_cast<double>(k) != *v)
    throw InputError("--slurm-tasks", "value " + args.value("slurm-tasks").value_or("") +
                                          " must be a whole number of tasks in [1, " +
                                          std::to_string(jobs::kMaxCalibrationTasks) + "]");
  if (executor != "slurm")
    throw InputError("--slurm-tasks",
                     "gives each Slurm run K MPI tasks: only with --executor "
                     "slurm (a local run is one process)");
  if (k > 1 && std::none_of(backends.begin(), backends.end(),
                            [](const std::string& b) { return b.rfind("coupled", 0) == 0; }))
    throw InputError("--slurm-tasks", "value " + std::to_string(k) +
                                          ": MPI tasks share the fluid strips of a "
                                          "coupled run, and backend '" +
                                          backends.front() +
                                          "' has none; use 1 or a coupled[:preset] backend");
  return k;
}

// The tasks one run of `backend` gets: K for the coupled backend, 1 for the others.
int tasksFor(const std::string& backend, int k) { return backend.rfind("coupled", 0) == 0 ? k : 1; }

jobs::SlurmConfig slurmConfig(const Args& args, const std::string& out) {
  jobs::SlurmConfig sc;
  sc.sharedDir = args.value("slurm-dir").value_or(out + ".slurm");
  sc.partition = args.value("slurm-partition").value_or("");
  sc.timeLimit = args.value("slurm-time").value_or("");
  sc.annulusBinary = args.value("slurm-annulus").value_or("");
  if (const char* conf = std::getenv("SLURM_CONF")) sc.slurmConf = conf;
  return sc;
}

std::unique_ptr<jobs::SlurmExecutor> slurmExecutor(jobs::SlurmClient& slurm,
                                                   const std::string& backend, int jobs,
                                                   int slurmTasks) {
  return std::make_unique<jobs::SlurmExecutor>(
      slurm, backend, jobs,
      [](const std::string& line) { std::cerr << "[slurm] " << line << "\n"; },
      tasksFor(backend, slurmTasks));
}

// More ranks than strips leave ranks idle: said once, here, not in every run's stderr.
void warnIdleRanks(const rom::CalibrationConfig& config, const std::vector<std::string>& backends,
                   int slurmTasks) {
  if (slurmTasks <= 1 || !config.baseScenario.fluid) return;
  for (const std::string& b : backends) {
    const auto colon = b.find(':');
    const auto preset =
        fidelityFromString(colon == std::string::npos ? "calibration" : b.substr(colon + 1));
    if (b.rfind("coupled", 0) != 0 || !preset) continue;
    const int strips = applyFidelity(config.baseScenario, *preset).fluid->strips;
    if (strips < slurmTasks)
      std::cerr << "[slurm] --slurm-tasks " << slurmTasks << ": the " << b << " runs have "
                << strips << " fluid strip(s); " << slurmTasks - strips
                << " rank(s) of each run step none\n";
  }
}

void printAccuracy(const rom::Model& model) {
  std::cout << "cross-validated accuracy (LOO | " << model.data().outputs.front().folds
            << "-fold):\n";
  for (const auto& o : model.data().outputs) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "  %-22s Q2 %.4f | %.4f  RMSE %.4g | %.4g  95%%-coverage %.2f | %.2f\n",
                  o.name.c_str(), o.leaveOneOut.q2, o.kFold.q2, o.leaveOneOut.rmse, o.kFold.rmse,
                  o.leaveOneOut.coverage95, o.kFold.coverage95);
    std::cout << buf;
  }
  if (const auto& f = model.data().fine) {
    std::cout << "level '" << f->name << "' (served; " << f->inputs.size()
              << " runs): LOO over its runs | the coarse level predicting them\n";
    for (std::size_t k = 0; k < f->outputs.size(); ++k) {
      const auto& o = f->outputs[k];
      char buf[256];
      std::snprintf(
          buf, sizeof buf,
          "  %-22s Q2 %.4f | %.4f  RMSE %.4g | %.4g  95%%-coverage %.2f | %.2f  rho %.3f\n",
          rom::outputNames()[k], o.leaveOneOut.q2, o.coarseOnFine.q2, o.leaveOneOut.rmse,
          o.coarseOnFine.rmse, o.leaveOneOut.coverage95, o.coarseOnFine.coverage95,
          o.cokriging.rho);
      std::cout << buf;
    }
  }
}

int run(const Args& args) {
  const std::string configPath = args.positional(0, "CONFIG.yaml");
  if (args.has("status")) return status(args, configPath);
  const std::string out = args.require("out");
  rom::CalibrationOptions opt;
  opt.jobs = parseJobs(args);
  const std::string executor = args.value("executor").value_or("local");
  if (executor != "local" && executor != "slurm")
    throw InputError("--executor", "'" + executor + "'; allowed: local, slurm");
  rom::CalibrationConfig config = rom::loadCalibrationConfig(configPath);
  std::vector<std::string> backendNames = {config.backend};
  for (const auto& level : config.levels) backendNames.push_back(level.backend);
  const int slurmTasks = slurmTasksFlag(args, executor, backendNames);
  opt.cacheDir =
      args.value("cache-dir").value_or(config.cacheDir.empty() ? out + ".cache" : config.cacheDir);
  opt.progress = &std::cerr;
  // Local runs checkpoint every 5 min of wall time by default: a coupled fine run takes hours.
  opt.checkpointWall_s = args.number("checkpoint-wall-s", 0.0, 1e9).value_or(300.0);
  if (executor != "local" && args.has("checkpoint-wall-s"))
    throw InputError("--checkpoint-wall-s",
                     "applies to the local executor's runs only (a Slurm array task is rerun "
                     "whole); drop it or use --executor local");
  const auto backend = rom::makeRunBackend(config.backend);
  opt.addedRuns = addedRuns(args, config, *backend);

  std::unique_ptr<jobs::SlurmClient> slurm;
  std::unique_ptr<jobs::SlurmExecutor> slurmExec;
  if (executor == "slurm") {
    slurm = std::make_unique<jobs::SlurmClient>(slurmConfig(args, out));
    slurmExec = slurmExecutor(*slurm, config.backend, opt.jobs, slurmTasks);
    opt.executor = slurmExec.get();
    warnIdleRanks(config, backendNames, slurmTasks);
  }
  rom::CalibrationStats stats;
  rom::FineLevelStats fineStats;
  std::unique_ptr<rom::RunBackend> fineBackend;
  std::unique_ptr<jobs::SlurmExecutor> fineSlurmExec;
  if (!config.levels.empty()) {
    fineBackend = rom::makeRunBackend(config.levels.front().backend);
    if (slurm)
      fineSlurmExec = slurmExecutor(*slurm, config.levels.front().backend, opt.jobs, slurmTasks);
  }
  rom::ModelData data = config.levels.empty()
                            ? rom::calibrate(config, *backend, opt, &stats)
                            : rom::calibrateLevels(config, *backend, *fineBackend, opt,
                                                   fineSlurmExec.get(), &stats, &fineStats);
  const rom::Model model(std::move(data));
  model.saveFile(out);
  std::cerr << "[calibrate] " << stats.runs << " runs (" << stats.cachedRuns << " from cache, "
            << stats.executedRuns << " executed on " << executor << ", " << stats.addedRuns
            << " added, " << stats.failedRuns << " failed and left out) in " << stats.wallTime_s
            << " s\n";
  if (fineBackend)
    std::cerr << "[calibrate] level '" << config.levels.front().name << "': " << fineStats.runs
              << " runs (" << fineStats.cachedRuns << " from cache, " << fineStats.executedRuns
              << " executed, " << fineStats.failedRuns << " failed and left out)\n";
  std::cout << "model '" << model.data().name << "' written to " << out << "\n";
  printAccuracy(model);
  return kExitOk;
}

const Registrar reg(
    {"calibrate",
     "annulus calibrate CONFIG.yaml --out MODEL.json | --status [--json] [--executor local|slurm] "
     "[--jobs N] [--checkpoint-wall-s S] "
     "[--cache-dir DIR] [--add-runs SUMMARY.json|DIR]... [--slurm-dir DIR] [--slurm-partition P] "
     "[--slurm-time HH:MM:SS] [--slurm-annulus PATH] [--slurm-tasks K]",
     "Design of experiments, runs through the configured backend (resumable: finished "
     "runs are cached by scenario hash), adaptive points, GP surrogate fit and "
     "cross-validated accuracy; writes the model artifact (JSON). --executor slurm submits "
     "the runs as one sbatch job array per batch (SLURM_CONF from the environment; --jobs = tasks "
     "at a time; --slurm-tasks K: each coupled run on K MPI tasks, srun --mpi=pmix, its ranks "
     "sharing the fluid strips, K in [1, 256]); "
     "--add-runs joins summary.json files of recomputations or simulate runs made with the "
     "same backend physics and preset. --status prints where the calibration stands "
     "(each initial run: done, failed or to run, with its inputs and figures; the time left) "
     "from the cache, running nothing. Local runs checkpoint into the cache's partial/ at most "
     "every --checkpoint-wall-s S of wall time (default 300, 0: never) and a calibration started "
     "again continues each cut-short run from its checkpoint, bit for bit (same build). A config "
     "with `levels:` (coarse, then fine: "
     "design nested, runs N) also runs a maximin subset of the coarse runs through the "
     "fine level's backend (its own cache) and writes a two-level model that serves "
     "the fine level (co-kriging); --status shows both.",
     {"out", "jobs", "executor", "cache-dir", "add-runs", "checkpoint-wall-s", "slurm-dir",
      "slurm-partition", "slurm-time", "slurm-annulus", "slurm-tasks"},
     {"status", "json"},
     run});

}  // namespace
}  // namespace annulus::cli
