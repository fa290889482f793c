// `annulus calibrate CONFIG.yaml --out MODEL.json [--executor local|slurm] [--jobs N] [--cache-dir DIR]
// [--add-runs PATH]...`: design of experiments, runs (cached by scenario hash: a killed calibration
// resumes), adaptive points, GP fit, cross-validated accuracy; writes the model artifact. With
// --executor slurm the runs are a Slurm job array (`annulus run-backend` per task) in --slurm-dir; --add-runs
// feeds back summary.json files (recomputation results, `annulus simulate` runs) as samples.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "annulus/core/error.hpp"
#include "annulus/rom/calibrate.hpp"
#include "annulus/rom/model.hpp"
#include "cli/command.hpp"
#include "jobs/slurm.hpp"

namespace annulus::cli {
namespace {

int run(const Args& args) {
  const std::string configPath = args.positional(0, "CONFIG.yaml");
  const std::string out = args.require("out");
  rom::CalibrationOptions opt;
  if (auto j = args.value("jobs")) {
    char* end = nullptr;
    const long n = std::strtol(j->c_str(), &end, 10);
    if (end == j->c_str() || *end != '\0' || n < 1 || n > 1024)
      throw InputError("--jobs", "value '" + *j + "' must be an integer in [1, 1024]");
    opt.jobs = static_cast<int>(n);
  }
  const std::string executor = args.value("executor").value_or("local");
  if (executor != "local" && executor != "slurm")
    throw InputError("--executor", "'" + executor + "'; allowed: local, slurm");
  rom::CalibrationConfig config = rom::loadCalibrationConfig(configPath);
  opt.cacheDir = args.value("cache-dir").value_or(config.cacheDir.empty() ? out + ".cache" : config.cacheDir);
  opt.progress = &std::cerr;
  const auto backend = rom::makeRunBackend(config.backend);

  // Feedback: summary.json files, or directories searched for them.
  for (const std::string& path : args.values("add-runs")) {
    namespace fs = std::filesystem;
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
      opt.addedRuns.push_back(rom::addedRunFromSummary(text.str(), f.string(), config, *backend));
    }
  }

  std::unique_ptr<jobs::SlurmClient> slurm;
  std::unique_ptr<jobs::SlurmExecutor> slurmExec;
  if (executor == "slurm") {
    jobs::SlurmConfig sc;
    sc.sharedDir = args.value("slurm-dir").value_or(out + ".slurm");
    sc.partition = args.value("slurm-partition").value_or("");
    sc.timeLimit = args.value("slurm-time").value_or("");
    sc.annulusBinary = args.value("slurm-annulus").value_or("");
    if (const char* conf = std::getenv("SLURM_CONF")) sc.slurmConf = conf;
    slurm = std::make_unique<jobs::SlurmClient>(sc);
    slurmExec = std::make_unique<jobs::SlurmExecutor>(
        *slurm, config.backend, opt.jobs, [](const std::string& line) { std::cerr << "[slurm] " << line << "\n"; });
    opt.executor = slurmExec.get();
  }
  rom::CalibrationStats stats;
  rom::ModelData data = rom::calibrate(config, *backend, opt, &stats);
  const rom::Model model(std::move(data));
  model.saveFile(out);
  std::cerr << "[calibrate] " << stats.runs << " runs (" << stats.cachedRuns << " from cache, "
            << stats.executedRuns << " executed on " << executor << ", " << stats.addedRuns << " added, "
            << stats.failedRuns << " failed and left out) in "
            << stats.wallTime_s << " s\n";
  std::cout << "model '" << model.data().name << "' written to " << out << "\n";
  std::cout << "cross-validated accuracy (LOO | " << model.data().outputs.front().folds << "-fold):\n";
  for (const auto& o : model.data().outputs) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "  %-22s Q2 %.4f | %.4f  RMSE %.4g | %.4g  95%%-coverage %.2f | %.2f\n", o.name.c_str(),
                  o.leaveOneOut.q2, o.kFold.q2, o.leaveOneOut.rmse, o.kFold.rmse, o.leaveOneOut.coverage95,
                  o.kFold.coverage95);
    std::cout << buf;
  }
  return kExitOk;
}

const Registrar reg({"calibrate",
                     "annulus calibrate CONFIG.yaml --out MODEL.json [--executor local|slurm] [--jobs N] "
                     "[--cache-dir DIR] [--add-runs SUMMARY.json|DIR]... [--slurm-dir DIR] [--slurm-partition P] "
                     "[--slurm-time HH:MM:SS] [--slurm-annulus PATH]",
                     "Design of experiments, runs through the configured backend (resumable: finished "
                     "runs are cached by scenario hash), adaptive points, GP surrogate fit and "
                     "cross-validated accuracy; writes the model artifact (JSON). --executor slurm submits "
                     "the runs as one sbatch job array per batch (SLURM_CONF from the environment; --jobs = tasks at a time); "
                     "--add-runs joins summary.json files of recomputations or simulate runs made with the "
                     "same backend physics and preset.",
                     {"out", "jobs", "executor", "cache-dir", "add-runs", "slurm-dir", "slurm-partition", "slurm-time",
                      "slurm-annulus"},
                     {},
                     run});

}  // namespace
}  // namespace annulus::cli
