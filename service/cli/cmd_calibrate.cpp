// `annulus calibrate CONFIG.yaml --out MODEL.json [--executor local] [--jobs N] [--cache-dir DIR]`:
// design of experiments, runs (cached by scenario hash: a killed calibration resumes), adaptive
// points, GP fit, cross-validated accuracy; writes the model artifact.
#include <cstdio>
#include <iostream>
#include <thread>

#include "annulus/core/error.hpp"
#include "annulus/rom/calibrate.hpp"
#include "annulus/rom/model.hpp"
#include "cli/command.hpp"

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
  if (executor == "slurm")
    throw InputError("--executor", "slurm is not available in this build; use --executor local");
  if (executor != "local") throw InputError("--executor", "'" + executor + "'; allowed: local, slurm");
  rom::CalibrationConfig config = rom::loadCalibrationConfig(configPath);
  opt.cacheDir = args.value("cache-dir").value_or(config.cacheDir.empty() ? out + ".cache" : config.cacheDir);
  opt.progress = &std::cerr;
  const auto backend = rom::makeRunBackend(config.backend);
  rom::CalibrationStats stats;
  rom::ModelData data = rom::calibrate(config, *backend, opt, &stats);
  const rom::Model model(std::move(data));
  model.saveFile(out);
  std::cerr << "[calibrate] " << stats.runs << " runs (" << stats.cachedRuns << " from cache, "
            << stats.executedRuns << " executed) in " << stats.wallTime_s << " s\n";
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
                     "[--cache-dir DIR]",
                     "Design of experiments, runs through the configured backend (resumable: finished "
                     "runs are cached by scenario hash), adaptive points, GP surrogate fit and "
                     "cross-validated accuracy; writes the model artifact (JSON).",
                     {"out", "jobs", "executor", "cache-dir"},
                     {},
                     run});

}  // namespace
}  // namespace annulus::cli
