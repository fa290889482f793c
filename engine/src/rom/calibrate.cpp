#include "annulus/rom/calibrate.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <numeric>
#include <ostream>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "annulus/core/did_you_mean.hpp"
#include "annulus/core/error.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/io/atomic_file.hpp"
#include "annulus/rom/doe.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"
#include "annulus/version.hpp"
#include "calibrate_levels_config.hpp"
#include "yaml_keys.hpp"

namespace annulus::rom {

namespace fs = std::filesystem;

// ---------------------------------------------------------------- config

namespace {

using detail::checkKeys;

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

double readNumber(const YAML::Node& n, const std::string& path, ProblemList& p) {
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) p.add(path, "must be finite");
    return v;
  } catch (const YAML::Exception&) {
    p.add(path, "must be a number");
    return 0.0;
  }
}

int readInt(const YAML::Node& parent, const std::string& path, const char* key, int lo, int hi,
            int def, ProblemList& p) {
  if (!parent || !parent[key]) return def;
  const double v = readNumber(parent[key], join(path, key), p);
  if (v != std::floor(v) || v < lo || v > hi) {
    p.add(join(path, key),
          "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return def;
  }
  return static_cast<int>(v);
}

std::string readString(const YAML::Node& parent, const char* key, const std::string& def) {
  if (!parent || !parent[key]) return def;
  return parent[key].as<std::string>();
}

// One input's range: a number (fixed), [lo, hi], or {range: [lo, hi], spacing: linear|log}.
void readInputRange(const YAML::Node& n, const OperatingPointField& field, InputRange& out,
                    ProblemList& p) {
  const std::string ip = std::string("inputs.") + field.key;
  InputRange r;
  YAML::Node range = n;
  if (n.IsMap()) {
    checkKeys(n, ip, {"range", "spacing"}, p);
    range = n["range"];
    const std::string spacing = readString(n, "spacing", "linear");
    if (spacing != "linear" && spacing != "log") p.add(ip + ".spacing", "allowed: linear, log");
    r.logSpacing = spacing == "log";
  }
  if (range.IsSequence() && range.size() == 2) {
    r.lo = readNumber(range[0], ip, p);
    r.hi = readNumber(range[1], ip, p);
  } else if (range.IsScalar()) {
    r.lo = r.hi = readNumber(range, ip, p);
  } else {
    p.add(ip, "must be a number (fixed) or [lo, hi]");
    return;
  }
  if (r.lo > r.hi) p.add(ip, "lo > hi");
  p.requireRange(ip, r.lo, field.lo, field.hi, field.unit, field.loExclusive);
  p.requireRange(ip, r.hi, field.lo, field.hi, field.unit, field.loExclusive);
  if (r.logSpacing && !(r.lo > 0)) p.add(ip + ".spacing", "log spacing needs lo > 0");
  out = r;
}

void readModalRom(const YAML::Node& root, CalibrationConfig& c, ProblemList& p) {
  if (const YAML::Node mr = root["modal_rom"]) {
    checkKeys(mr, "modal_rom", {"elements", "basis_modes_per_group"}, p);
    c.modal.elements = readInt(mr, "modal_rom", "elements", 4, 2000, c.modal.elements, p);
    c.modal.basisModesPerGroup = readInt(mr, "modal_rom", "basis_modes_per_group", 1,
                                         kMaxBasisPerGroup, c.modal.basisModesPerGroup, p);
  }
}

void readBaseScenario(const YAML::Node& root, const std::string& path, CalibrationConfig& c,
                      ProblemList& p) {
  const std::string scen = readString(root, "scenario", "");
  if (scen.empty()) {
    p.add("scenario", "missing (path of the base scenario YAML, relative to this file)");
  } else {
    c.scenarioPath =
        fs::path(scen).is_absolute() ? scen : (fs::path(path).parent_path() / scen).string();
    try {
      c.baseScenario = loadScenarioFile(c.scenarioPath);
      if (!c.baseScenario.fluid) p.add("scenario", "the base scenario needs a fluid block");
    } catch (const InputError& e) {
      for (const auto& q : e.problems()) p.add("scenario: " + q.path, q.message);
    }
  }
}

void readDesign(const YAML::Node& root, CalibrationConfig& c, ProblemList& p) {
  if (const YAML::Node d = root["design"]) {
    checkKeys(d, "design",
              {"method", "initial_runs", "adaptive_runs", "adaptive_batch", "seed", "candidates"},
              p);
    c.designMethod = readString(d, "method", c.designMethod);
    if (c.designMethod != "maximin_lhs" && c.designMethod != "sobol")
      p.add("design.method", "'" + c.designMethod + "'; allowed: maximin_lhs, sobol");
    c.initialRuns = readInt(d, "design", "initial_runs", 2, 100000, c.initialRuns, p);
    c.adaptiveRuns = readInt(d, "design", "adaptive_runs", 0, 100000, c.adaptiveRuns, p);
    c.adaptiveBatch = readInt(d, "design", "adaptive_batch", 1, 1000, c.adaptiveBatch, p);
    c.seed = static_cast<std::uint64_t>(readInt(d, "design", "seed", 0, 2000000000, 1, p));
    c.candidates = readInt(d, "design", "candidates", 16, 1 << 20, c.candidates, p);
  }
}

// The ranges of the operating-point inputs; an input not listed stays at the base scenario's value.
void readInputs(const YAML::Node& root, CalibrationConfig& c, ProblemList& p) {
  const auto& fields = operatingPointFields();
  c.ranges.assign(fields.size(), InputRange{});
  const OperatingPoint basePoint = operatingPointOf(c.baseScenario);
  for (std::size_t i = 0; i < fields.size(); ++i)
    c.ranges[i].lo = c.ranges[i].hi = basePoint.*(fields[i].member);
  if (const YAML::Node in = root["inputs"]) {
    std::vector<std::string> keys;
    for (const auto& f : fields) keys.push_back(f.key);
    checkKeys(in, "inputs", keys, p);
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (const YAML::Node n = in[fields[i].key]) readInputRange(n, fields[i], c.ranges[i], p);
    }
  } else {
    p.add("inputs", "missing (the ranges of the operating-point inputs)");
  }
}

void readSurrogate(const YAML::Node& root, CalibrationConfig& c, ProblemList& p) {
  if (const YAML::Node s = root["surrogate"]) {
    checkKeys(s, "surrogate", {"kernel", "restarts", "max_iterations", "cv_folds"}, p);
    const std::string kernel = readString(s, "kernel", "matern52");
    if (kernel != "matern52") p.add("surrogate.kernel", "'" + kernel + "'; allowed: matern52");
    c.gp.starts = readInt(s, "surrogate", "restarts", 1, 100, c.gp.starts, p);
    c.gp.maxIterations = readInt(s, "surrogate", "max_iterations", 1, 10000, c.gp.maxIterations, p);
    c.cvFolds = readInt(s, "surrogate", "cv_folds", 2, 100, c.cvFolds, p);
  }
}

void readResonance(const YAML::Node& root, CalibrationConfig& c, ProblemList& p) {
  if (const YAML::Node r = root["resonance"]) {
    checkKeys(r, "resonance", {"bit_blade_count", "separation", "rpm_range", "modes"}, p);
    c.resonance.bitBladeCount =
        readInt(r, "resonance", "bit_blade_count", 1, 20, c.resonance.bitBladeCount, p);
    if (r["separation"]) {
      c.resonance.separation = readNumber(r["separation"], "resonance.separation", p);
      p.requireRange("resonance.separation", c.resonance.separation, 0.0, 1.0, "", true, true);
    }
    if (r["rpm_range"]) {
      if (!r["rpm_range"].IsSequence() || r["rpm_range"].size() != 2)
        p.add("resonance.rpm_range", "must be [lo, hi]");
      else {
        c.resonance.rpmRangeLo = readNumber(r["rpm_range"][0], "resonance.rpm_range", p);
        c.resonance.rpmRangeHi = readNumber(r["rpm_range"][1], "resonance.rpm_range", p);
        if (!(c.resonance.rpmRangeLo < c.resonance.rpmRangeHi))
          p.add("resonance.rpm_range", "must be increasing");
      }
    }
    c.modes = readInt(r, "resonance", "modes", 1, 64, c.modes, p);
  }
}

}  // namespace

CalibrationConfig loadCalibrationConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "cannot open the calibration config");
  } catch (const YAML::Exception& e) {
    throw InputError(path, std::string("not valid YAML: ") + e.what());
  }
  ProblemList p;
  CalibrationConfig c;
  checkKeys(
      root, "",
      {"name", "version", "description", "scenario", "backend", "solver_label", "resolution_preset",
       "design", "inputs", "surrogate", "resonance", "modal_rom", "cache_dir", "levels"},
      p);
  c.name = readString(root, "name", "");
  if (c.name.empty()) p.add("name", "missing");
  c.version = readString(root, "version", c.version);
  c.description = readString(root, "description", "");
  c.backend = readString(root, "backend", c.backend);
  readModalRom(root, c, p);
  c.solverLabel = readString(root, "solver_label", "");
  c.resolutionPreset = readString(root, "resolution_preset", c.resolutionPreset);
  c.cacheDir = readString(root, "cache_dir", "");
  if (!c.cacheDir.empty() && fs::path(c.cacheDir).is_relative())
    c.cacheDir = (fs::path(path).parent_path() / c.cacheDir).string();
  readBaseScenario(root, path, c, p);
  readDesign(root, c, p);
  readInputs(root, c, p);
  readSurrogate(root, c, p);
  readResonance(root, c, p);
  if (const YAML::Node lv = root["levels"])
    detail::readLevelsConfig(lv, path, root["backend"].IsDefined(), c, p);
  p.throwIfAny();
  c.resonance.holeDiameter_m = c.baseScenario.well.holeDiameter_m;
  c.resonance.pipeDiameter_m = c.baseScenario.string.outerDiameter_m;
  return c;
}

// ---------------------------------------------------------------- cache and executor

RunCache::RunCache(std::string dir, bool create) : dir_(std::move(dir)) {
  if (create) fs::create_directories(dir_);
}

std::optional<RunResult> RunCache::get(const std::string& hash) const {
  std::ifstream in(fs::path(dir_) / (hash + ".json"));
  if (!in) return std::nullopt;
  try {
    std::ostringstream text;
    text << in.rdbuf();
    return runResultFromJson(text.str(), hash);
  } catch (const std::exception&) {
    return std::nullopt;  // a damaged cache entry is simply run again
  }
}

void RunCache::put(const std::string& hash, const RunResult& r) const {
  io::writeFileAtomically(fs::path(dir_) / (hash + ".json"), runResultToJson(r) + "\n");
}

std::string partialRunsDir(const std::string& cacheDir) {
  return (fs::path(cacheDir) / "partial").string();
}

RunControl LocalExecutor::control(const Scenario& run, std::mutex& logMutex) const {
  RunControl rc;
  if (checkpoints_.dir.empty() || checkpoints_.wall_s <= 0.0) return rc;
  const std::string hash = scenarioHash(run);
  rc.workDir = (fs::path(checkpoints_.dir) / hash).string();
  rc.checkpointWall_s = checkpoints_.wall_s;
  std::ostream* log = checkpoints_.log;
  if (!log) return rc;
  const std::string name = "[calibrate] run " + hash.substr(0, 12);
  rc.resumed = [log, name, &logMutex](double fraction, double time_s) {
    char buf[120];
    std::snprintf(buf, sizeof buf, " continues from its checkpoint at %.0f %% (t = %.4g s)\n",
                  100.0 * fraction, time_s);
    const std::lock_guard<std::mutex> lock(logMutex);
    *log << name << buf << std::flush;
  };
  rc.refused = [log, name, &logMutex](const std::string& why) {
    const std::lock_guard<std::mutex> lock(logMutex);
    *log << name << ": its checkpoint cannot be continued (" << why << "); run afresh\n"
         << std::flush;
  };
  return rc;
}

void LocalExecutor::execute(const std::vector<Scenario>& runs,
                            const std::function<void(std::size_t, const RunResult&)>& onDone) {
  // A run that throws is handed on as a failed result (RunResult::failure, the reason), so one
  // bad point neither stops the other runs nor loses their results.
  std::atomic<std::size_t> next{0};
  std::mutex doneMutex;  // also serialises the runs' notes with the progress lines
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= runs.size()) return;
      const auto t0 = std::chrono::steady_clock::now();
      RunResult r;
      try {
        r = backend_.run(runs[i], control(runs[i], doneMutex));
      } catch (const std::exception& e) {
        r = RunResult{};
        r.failure = e.what();
      } catch (...) {
        r = RunResult{};
        r.failure = "unknown error";
      }
      if (!r.failure.empty())
        r.wallTime_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::lock_guard<std::mutex> lock(doneMutex);
      onDone(i, r);
    }
  };
  const int n = std::min<int>(jobs_, static_cast<int>(std::max<std::size_t>(1, runs.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

AddedRun addedRunFromSummary(const std::string& summaryJson, const std::string& source,
                             const CalibrationConfig& c, const RunBackend& backend) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(summaryJson);
  } catch (const std::exception& e) {
    throw InputError(source, std::string("not JSON: ") + e.what());
  }
  if (!j.is_object() || !j.contains("scenario"))
    throw InputError(
        source,
        "has no 'scenario' (expected a summary.json of `annulus simulate` or a recomputation)");
  AddedRun a;
  a.source = source;
  nlohmann::json scenario = j["scenario"];
  if (scenario.is_object())
    scenario.erase("applied_defaults");  // a record of the run, not an input
  const Scenario s = loadScenarioText(scenario.dump(), source + ".scenario");
  a.point = operatingPointOf(s);
  a.result = runResultFromSummary(summaryJson, source);
  if (const std::string why =
          backend.incompatibility(applyOperatingPoint(c.baseScenario, a.point), summaryJson);
      !why.empty())
    throw InputError(source, "cannot join this calibration: " + why);
  const auto& fields = operatingPointFields();
  ProblemList p;
  for (std::size_t i = 0; i < fields.size() && i < c.ranges.size(); ++i) {
    const double v = a.point.*(fields[i].member);
    const InputRange& r = c.ranges[i];
    const double tol = 1e-9 * std::max(1.0, std::abs(r.hi));
    if (v < r.lo - tol || v > r.hi + tol)
      p.add(source + ".scenario: " + fields[i].key,
            "value " + formatNumber(v) + " is outside the calibration range [" +
                formatNumber(r.lo) + ", " + formatNumber(r.hi) + "] " + fields[i].unit);
  }
  p.throwIfAny();
  return a;
}

// ---------------------------------------------------------------- design and fit

std::vector<OperatingPoint> mapDesign(const Eigen::MatrixXd& unit, const CalibrationConfig& c) {
  const auto& fields = operatingPointFields();
  std::vector<int> varying;
  for (std::size_t i = 0; i < c.ranges.size(); ++i)
    if (c.ranges[i].hi > c.ranges[i].lo) varying.push_back(static_cast<int>(i));
  std::vector<OperatingPoint> out(static_cast<std::size_t>(unit.rows()));
  for (Eigen::Index r = 0; r < unit.rows(); ++r) {
    OperatingPoint& op = out[static_cast<std::size_t>(r)];
    for (std::size_t i = 0; i < fields.size(); ++i) op.*(fields[i].member) = c.ranges[i].lo;
    for (std::size_t v = 0; v < varying.size() && Eigen::Index(v) < unit.cols(); ++v) {
      const InputRange& g = c.ranges[static_cast<std::size_t>(varying[v])];
      const double u = unit(r, static_cast<Eigen::Index>(v));
      op.*(fields[static_cast<std::size_t>(varying[v])].member) =
          g.logSpacing ? std::exp(std::log(g.lo) + u * (std::log(g.hi) - std::log(g.lo)))
                       : g.lo + u * (g.hi - g.lo);
    }
  }
  return out;
}

namespace {

int varyingCount(const CalibrationConfig& c) {
  int n = 0;
  for (const auto& r : c.ranges) n += r.hi > r.lo ? 1 : 0;
  return n;
}

double outputOf(const RunResult& r, int k) {
  switch (k) {
    case 0:
      return r.frictionTorque_Nm;
    case 1:
      return r.deviationAngle_deg;
    case 2:
      return r.sfed_J_per_m;
    case 3:
      return r.tree_J;
    default:
      return r.contactForce_N;
  }
}

std::string isoNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

// SFED and TREE are learnt as the torque that does their work (features.hpp, outputWorkScale):
// on the 64 initial two-way runs this took SFED's 5-fold Q2 from 0.59 to 0.95 and TREE's from
// 0.97 to 0.999 (models/slimhole-76mm/README.md).
std::string targetOf(int k) { return k == 2 || k == 3 ? kTargetResidualPerWork : kTargetResidual; }

struct FeatureTable {
  Eigen::MatrixXd raw;  // n x kFeatureCount
  std::vector<OutputVector> baselines;
  std::vector<OutputVector> workScales;  // outputWorkScale of each run
};

FeatureTable featureTable(const Scenario& base, const std::vector<OperatingPoint>& inputs) {
  FeatureTable t;
  t.raw.resize(static_cast<Eigen::Index>(inputs.size()), kFeatureCount);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const Scenario s = applyOperatingPoint(base, inputs[i]);
    const DerivedQuantities d = derive(s);
    const FeatureParameters fp = featureParametersFromScenario(s, d);
    const FeatureVector f = dimensionlessGroups(fp);
    for (int k = 0; k < kFeatureCount; ++k) t.raw(static_cast<Eigen::Index>(i), k) = f[k];
    t.baselines.push_back(softStringBaseline(fp));
    t.workScales.push_back(outputWorkScale(fp));
  }
  return t;
}

}  // namespace

CvMetrics cvMetrics(const Eigen::VectorXd& y, const Eigen::VectorXd& yhat,
                    const Eigen::VectorXd& sd) {
  CvMetrics m;
  const double n = static_cast<double>(y.size());
  const double ssRes = (y - yhat).squaredNorm();
  const double ssTot = (y.array() - y.mean()).square().sum();
  m.q2 = ssTot > 0 ? 1.0 - ssRes / ssTot : (ssRes == 0 ? 1.0 : 0.0);
  m.rmse = std::sqrt(ssRes / n);
  int inside = 0;
  for (Eigen::Index i = 0; i < y.size(); ++i)
    inside += std::abs(y(i) - yhat(i)) <= 1.96 * sd(i) ? 1 : 0;
  m.coverage95 = inside / n;
  return m;
}

void kFoldPredictions(const Eigen::MatrixXd& X, const Eigen::VectorXd& t,
                      const GpHyperparameters& h, int folds, std::uint64_t seed,
                      Eigen::VectorXd& mean, Eigen::VectorXd& sd) {
  const Eigen::Index n = X.rows();
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  std::mt19937_64 rng(seed);
  std::shuffle(order.begin(), order.end(), rng);
  mean.resize(n);
  sd.resize(n);
  folds = std::max(2, std::min<int>(folds, static_cast<int>(n)));
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::Index> train, test;
    for (Eigen::Index i = 0; i < n; ++i)
      (i % folds == f ? test : train).push_back(order[static_cast<std::size_t>(i)]);
    Eigen::MatrixXd Xt(static_cast<Eigen::Index>(train.size()), X.cols());
    Eigen::VectorXd tt(static_cast<Eigen::Index>(train.size()));
    for (std::size_t i = 0; i < train.size(); ++i) {
      Xt.row(static_cast<Eigen::Index>(i)) = X.row(train[i]);
      tt(static_cast<Eigen::Index>(i)) = t(train[i]);
    }
    const GaussianProcess gp(Xt, tt, h);
    for (Eigen::Index i : test) {
      const Eigen::VectorXd x = X.row(i).transpose();
      double m = 0, v = 0;
      gp.predict(x.data(), m, v);
      mean(i) = m;
      sd(i) = std::sqrt(v);
    }
  }
}

ModelData fitSurrogate(const CalibrationConfig& c, const std::vector<OperatingPoint>& inputs,
                       const std::vector<RunResult>& results) {
  const Eigen::Index n = static_cast<Eigen::Index>(inputs.size());
  Scenario base = c.baseScenario;
  ModelData m;
  m.name = c.name;
  m.version = c.version;
  m.description = c.description;
  m.createdAt = isoNow();
  m.baseScenario = c.baseScenario;
  m.trainingInputs = inputs;
  m.resonance = c.resonance;
  m.modeCount = c.modes;
  m.modal = c.modal;
  const auto& fields = operatingPointFields();
  for (std::size_t i = 0; i < fields.size(); ++i)
    m.envelope.push_back({fields[i].key, c.ranges[i].lo, c.ranges[i].hi});

  const FeatureTable ft = featureTable(base, inputs);
  for (int k = 0; k < kFeatureCount; ++k) {
    const double mu = ft.raw.col(k).mean();
    const double sd = std::sqrt((ft.raw.col(k).array() - mu).square().sum() /
                                std::max<double>(1.0, double(n - 1)));
    m.featureMean[k] = mu;
    // A feature that does not vary in the design keeps unit scale (it then carries no information).
    m.featureScale[k] = sd > 1e-12 * std::max(1.0, std::abs(mu)) ? sd : 1.0;
  }
  Eigen::MatrixXd X(n, kFeatureCount);
  for (int k = 0; k < kFeatureCount; ++k)
    X.col(k) = (ft.raw.col(k).array() - m.featureMean[k]) / m.featureScale[k];

  for (int k = 0; k < kOutputCount; ++k) {
    OutputModel o;
    o.name = outputNames()[k];
    o.target = targetOf(k);
    Eigen::VectorXd y(n), resid(n), base_k(n), work_k(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      y(i) = outputOf(results[static_cast<std::size_t>(i)], k);
      base_k(i) = ft.baselines[static_cast<std::size_t>(i)][k];
      work_k(i) = o.workScale(ft.workScales[static_cast<std::size_t>(i)], k);
      resid(i) = (y(i) - base_k(i)) / work_k(i);
      o.observed.push_back(y(i));
    }
    o.targetMean = resid.mean();
    const double sd = std::sqrt((resid.array() - o.targetMean).square().sum() /
                                std::max<double>(1.0, double(n - 1)));
    o.targetScale = sd > 1e-12 * std::max(1.0, std::abs(o.targetMean)) ? sd : 1.0;
    const Eigen::VectorXd t = (resid.array() - o.targetMean) / o.targetScale;
    GpFitOptions opts = c.gp;
    opts.seed = c.seed * 1000003ULL + static_cast<std::uint64_t>(k);
    o.hyper = GaussianProcess::optimise(X, t, opts);
    const GaussianProcess gp(X, t, o.hyper);
    Eigen::VectorXd looMean, looVar;
    gp.leaveOneOut(looMean, looVar);
    o.leaveOneOut = cvMetrics(
        y, base_k.array() + work_k.array() * (o.targetMean + o.targetScale * looMean.array()),
        o.targetScale * work_k.array() * looVar.cwiseSqrt().array());
    Eigen::VectorXd kfMean, kfSd;
    o.folds = std::max(2, std::min<int>(c.cvFolds, static_cast<int>(n)));
    kFoldPredictions(X, t, o.hyper, o.folds, opts.seed, kfMean, kfSd);
    o.kFold = cvMetrics(
        y, base_k.array() + work_k.array() * (o.targetMean + o.targetScale * kfMean.array()),
        o.targetScale * work_k.array() * kfSd.array());
    m.outputs.push_back(std::move(o));
  }
  return m;
}

// ---------------------------------------------------------------- pipeline

namespace {

// The record of one adaptive round: the scenario hashes of the finished runs the surrogate was
// fitted to, and the points it chose (every operating-point field; doubles round-trip exactly).
void writeAdaptiveRound(const fs::path& path, const std::vector<std::string>& fittedTo,
                        const std::vector<OperatingPoint>& chosen) {
  nlohmann::json j;
  j["fitted_to"] = fittedTo;
  j["chosen"] = nlohmann::json::array();
  for (const OperatingPoint& p : chosen) {
    nlohmann::json o;
    for (const auto& f : operatingPointFields()) o[f.key] = p.*(f.member);
    j["chosen"].push_back(o);
  }
  fs::create_directories(path.parent_path());
  io::writeFileAtomically(path, j.dump(1) + "\n");
}

std::optional<std::vector<OperatingPoint>> readAdaptiveRound(
    const fs::path& path, const std::vector<std::string>& fittedTo, int batch) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.at("fitted_to").get<std::vector<std::string>>() != fittedTo) return std::nullopt;
    std::vector<OperatingPoint> out;
    for (const auto& o : j.at("chosen")) {
      OperatingPoint p;
      for (const auto& f : operatingPointFields()) p.*(f.member) = o.at(f.key).get<double>();
      validateOperatingPoint(p);
      out.push_back(p);
    }
    if (static_cast<int>(out.size()) != batch) return std::nullopt;
    return out;
  } catch (const std::exception&) {
    return std::nullopt;  // a damaged record: choose again
  }
}

class Progress {
 public:
  Progress(std::ostream* out, int total)
      : out_(out), total_(total), t0_(std::chrono::steady_clock::now()) {}
  void setTotal(int total) { total_ = total; }
  void cached() {
    ++done_;
    ++cached_;
  }
  // One line per finished run: which point (rpm, viscosity), what it gave, its own wall time, and
  // the calibration's elapsed time and ETA.
  void executed(const std::string& hash, const OperatingPoint& p, const RunResult& r) {
    ++done_;
    ++executed_;
    if (!out_) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
    const double perRun = executed_ > 0 ? elapsed / executed_ : 0.0;
    const double eta = perRun * std::max(0, total_ - done_);
    char what[160];
    if (r.failure.empty())
      std::snprintf(what, sizeof what, "friction %.3f N m, deviation %.2f deg, contact %.1f N",
                    r.frictionTorque_Nm, r.deviationAngle_deg, r.contactForce_N);
    else
      std::snprintf(what, sizeof what, "FAILED");
    char buf[400];
    std::snprintf(
        buf, sizeof buf,
        "[calibrate] run %d/%d (%d cached) %s at %.0f rpm, %.3g m2/s: %s; run wall %.1f s; "
        "elapsed %.1f s ETA %.1f s\n",
        done_, total_, cached_, hash.substr(0, 12).c_str(), p.rotarySpeed_rpm,
        p.kinematicViscosity_m2_s, what, r.wallTime_s, elapsed, eta);
    *out_ << buf << std::flush;
  }
  void note(const std::string& s) {
    if (out_) *out_ << "[calibrate] " << s << "\n" << std::flush;
  }
  int cachedCount() const { return cached_; }
  int executedCount() const { return executed_; }

 private:
  std::ostream* out_;
  int total_;
  int done_ = 0, cached_ = 0, executed_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

// Runs the points, using and filling the cache; results in input order.
std::vector<RunResult> runPoints(const CalibrationConfig& c,
                                 const std::vector<OperatingPoint>& points, const RunCache& cache,
                                 Executor& exec, Progress& progress,
                                 std::vector<std::string>& hashes) {
  std::vector<RunResult> results(points.size());
  std::vector<Scenario> pending;
  std::vector<std::size_t> pendingIndex;
  std::vector<std::string> pendingHash;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Scenario s = applyOperatingPoint(c.baseScenario, points[i]);
    const std::string h = scenarioHash(s);
    hashes.push_back(h);
    if (auto r = cache.get(h)) {
      results[i] = *r;
      progress.cached();
    } else {
      pending.push_back(s);
      pendingIndex.push_back(i);
      pendingHash.push_back(h);
    }
  }
  exec.execute(pending, [&](std::size_t j, const RunResult& r) {
    cache.put(pendingHash[j], r);  // persisted at once: a killed calibration resumes from here
    results[pendingIndex[j]] = r;
    progress.executed(pendingHash[j], points[pendingIndex[j]], r);
    if (!r.failure.empty())
      progress.note("run " + pendingHash[j].substr(0, 12) +
                    " FAILED (left out of the fit; cached as failed, delete " + pendingHash[j] +
                    ".json in the cache to run it again): " + r.failure);
  });
  return results;
}

// The runs that finished, for the fit; the failed ones are listed in `failed`.
struct Finished {
  std::vector<OperatingPoint> points;
  std::vector<RunResult> results;
  std::vector<std::string> hashes;
  std::vector<Provenance::FailedRun> failed;
};

Finished finishedRuns(const std::vector<OperatingPoint>& points,
                      const std::vector<RunResult>& results,
                      const std::vector<std::string>& hashes) {
  Finished f;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!results[i].failure.empty()) {
      f.failed.push_back({hashes[i], results[i].failure});
      continue;
    }
    f.points.push_back(points[i]);
    f.results.push_back(results[i]);
    f.hashes.push_back(hashes[i]);
  }
  // A few failed points are a gap in the design; most of them failing is a broken setup.
  if (f.points.size() < std::max<std::size_t>(4, (points.size() + 1) / 2)) {
    std::string what = std::to_string(f.failed.size()) + " of " + std::to_string(points.size()) +
                       " runs failed, too few left to fit:";
    for (std::size_t k = 0; k < f.failed.size() && k < 10; ++k)
      what += "\n  scenario " + f.failed[k].scenarioHash.substr(0, 12) + ": " + f.failed[k].reason;
    throw std::runtime_error(what);
  }
  return f;
}

// One adaptive round's choice: the batch of candidates where the surrogate fitted to the finished
// runs is least sure (largest predictive std relative to the output's signal std, max over
// outputs), chosen greedily, each conditioning the GPs as if already observed (the variance does
// not depend on the observed value), so a batch spreads out.
std::vector<OperatingPoint> chooseAdaptivePoints(const CalibrationConfig& c, const Finished& now,
                                                 int dims, int round, int batch) {
  const ModelData fit = fitSurrogate(c, now.points, now.results);
  const Model model(fit);
  const Eigen::MatrixXd candUnit = sobol(c.candidates, std::min(dims, kSobolMaxDimension),
                                         1 + c.initialRuns + round * c.candidates);
  const std::vector<OperatingPoint> cand = mapDesign(candUnit, c);
  std::vector<FeatureVector> candZ;
  for (const auto& op : cand) candZ.push_back(model.normalisedFeatures(op));
  std::vector<GaussianProcess> gps;
  for (int k = 0; k < kOutputCount; ++k) gps.push_back(model.gp(k));
  std::vector<OperatingPoint> chosen;
  std::vector<bool> taken(cand.size(), false);
  for (int b = 0; b < batch; ++b) {
    std::size_t best = 0;
    double bestScore = -1.0;
    for (std::size_t i = 0; i < cand.size(); ++i) {
      if (taken[i]) continue;
      double score = 0.0;
      for (int k = 0; k < kOutputCount; ++k) {
        double m = 0, v = 0;
        gps[k].predict(candZ[i].data(), m, v);
        score = std::max(score, std::sqrt(v / gps[k].hyperparameters().signalVariance));
      }
      if (score > bestScore) {
        bestScore = score;
        best = i;
      }
    }
    taken[best] = true;
    chosen.push_back(cand[best]);
    for (int k = 0; k < kOutputCount; ++k) {
      Eigen::MatrixXd X(gps[k].size() + 1, kFeatureCount);
      X.topRows(gps[k].size()) = gps[k].inputs();
      for (int j = 0; j < kFeatureCount; ++j) X(gps[k].size(), j) = candZ[best][j];
      Eigen::VectorXd t(gps[k].size() + 1);
      t.head(gps[k].size()) = gps[k].targets();
      double m = 0, v = 0;
      gps[k].predict(candZ[best].data(), m, v);
      t(gps[k].size()) = m;
      gps[k] = GaussianProcess(X, t, gps[k].hyperparameters());
    }
  }
  return chosen;
}

// Where round `round` (0-based) of the adaptive design is recorded in a run cache.
fs::path adaptiveRoundPath(const std::string& cacheDir, int round) {
  return fs::path(cacheDir) / "adaptive-rounds" / ("round-" + std::to_string(round + 1) + ".json");
}

Eigen::MatrixXd initialDesign(const CalibrationConfig& c, int dims) {
  return c.designMethod == "sobol" ? sobol(c.initialRuns, dims, 1)  // skip the origin (a corner)
                                   : maximinLatinHypercube(c.initialRuns, dims, c.seed);
}
}  // namespace

CalibrationPlan calibrationPlan(const CalibrationConfig& c, const std::string& cacheDirIn) {
  const std::string cacheDir = !cacheDirIn.empty() ? cacheDirIn : c.cacheDir;
  if (cacheDir.empty()) throw InputError("cache_dir", "no cache directory given");
  const int dims = varyingCount(c);
  if (dims == 0) throw InputError("inputs", "no input varies (every range has lo == hi)");
  CalibrationPlan plan;
  plan.cacheDir = cacheDir;
  plan.adaptiveRuns = c.adaptiveRuns;
  std::set<std::string> design;
  const RunCache cache(cacheDir, /*create=*/false);  // a status runs nothing, so writes nothing
  for (const OperatingPoint& p : mapDesign(initialDesign(c, dims), c)) {
    PlannedRun r;
    r.point = p;
    r.scenarioHash = scenarioHash(applyOperatingPoint(c.baseScenario, p));
    r.result = cache.get(r.scenarioHash);
    design.insert(r.scenarioHash);
    plan.initial.push_back(std::move(r));
  }
  // The recorded adaptive rounds, checked as calibrate() checks them: each fitted to the finished
  // runs before it. A round with a run still to make ends the list (the next is fitted to it).
  std::vector<std::string> finished;
  for (const PlannedRun& r : plan.initial)
    if (r.result && r.result->failure.empty()) finished.push_back(r.scenarioHash);
  for (int round = 0, added = 0; added < c.adaptiveRuns; ++round) {
    const int batch = std::min(c.adaptiveBatch, c.adaptiveRuns - added);
    const std::optional<std::vector<OperatingPoint>> kept =
        readAdaptiveRound(adaptiveRoundPath(cacheDir, round), finished, batch);
    if (!kept) break;
    bool complete = true;
    for (const OperatingPoint& p : *kept) {
      PlannedRun r;
      r.point = p;
      r.scenarioHash = scenarioHash(applyOperatingPoint(c.baseScenario, p));
      r.result = cache.get(r.scenarioHash);
      design.insert(r.scenarioHash);
      complete = complete && r.result.has_value();
      if (r.result && r.result->failure.empty()) finished.push_back(r.scenarioHash);
      plan.adaptive.push_back(std::move(r));
    }
    added += batch;
    if (!complete) break;
  }
  std::error_code absent;
  for (const auto& e : fs::directory_iterator(cacheDir, absent))
    if (e.is_regular_file() && e.path().extension() == ".json" &&
        !design.count(e.path().stem().string()))
      ++plan.otherCachedRuns;
  return plan;
}

namespace {

// The runs of a calibration so far, in design order.
struct DesignRuns {
  std::vector<OperatingPoint> points;
  std::vector<RunResult> results;
  std::vector<std::string> hashes;
};

// Runs made elsewhere join the design (and the cache, so a rerun finds them again); returns how
// many joined.
int joinAddedRuns(const CalibrationConfig& c, const std::vector<AddedRun>& addedRuns,
                  const RunCache& cache, Progress& progress, DesignRuns& runs) {
  int addedCount = 0;
  for (const AddedRun& a : addedRuns) {
    const std::string h = scenarioHash(applyOperatingPoint(c.baseScenario, a.point));
    if (std::find(runs.hashes.begin(), runs.hashes.end(), h) != runs.hashes.end()) {
      progress.note("added run " + a.source + " is already in the design (scenario " +
                    h.substr(0, 12) + "); not counted twice");
      continue;
    }
    cache.put(h, a.result);
    runs.points.push_back(a.point);
    runs.results.push_back(a.result);
    runs.hashes.push_back(h);
    ++addedCount;
  }
  if (!addedRuns.empty())
    progress.note(std::to_string(addedCount) + " added runs joined the design");
  return addedCount;
}

// One adaptive round's points: the ones recorded for these finished runs, or a new choice where
// the surrogate is least sure (recorded for the next resume).
std::vector<OperatingPoint> adaptiveRoundPoints(const CalibrationConfig& c, const RunCache& cache,
                                                const Finished& now, int dims, int round, int batch,
                                                Progress& progress) {
  const fs::path recordPath = adaptiveRoundPath(cache.dir(), round);
  if (std::optional<std::vector<OperatingPoint>> kept =
          readAdaptiveRound(recordPath, now.hashes, batch)) {
    progress.note("adaptive round " + std::to_string(round + 1) + ": " +
                  std::to_string(kept->size()) + " points chosen before (" +
                  recordPath.filename().string() + ")");
    return std::move(*kept);
  }
  std::vector<OperatingPoint> chosen = chooseAdaptivePoints(c, now, dims, round, batch);
  progress.note("adaptive round " + std::to_string(round + 1) + ": " +
                std::to_string(chosen.size()) + " points where the surrogate is least sure");
  writeAdaptiveRound(recordPath, now.hashes, chosen);
  return chosen;
}

// Adaptive rounds: fit, then add the candidates where the surrogate is least sure
// (chooseAdaptivePoints). Each round's choice is kept in the cache (adaptive-rounds/round-N.json,
// with the runs it was fitted to): a resumed calibration takes the points already chosen instead
// of choosing again, so a change in the surrogate's code between runs of the calibration never
// turns runs already made into new ones. A record fitted to other runs (another design) is ignored
// and overwritten.
void runAdaptiveRounds(const CalibrationConfig& c, int dims, const RunCache& cache, Executor& exec,
                       Progress& progress, DesignRuns& runs) {
  for (int added = 0, round = 0; added < c.adaptiveRuns; ++round) {
    const int batch = std::min(c.adaptiveBatch, c.adaptiveRuns - added);
    const Finished now = finishedRuns(runs.points, runs.results, runs.hashes);
    const std::vector<OperatingPoint> chosen =
        adaptiveRoundPoints(c, cache, now, dims, round, batch, progress);
    const std::vector<RunResult> more = runPoints(c, chosen, cache, exec, progress, runs.hashes);
    runs.points.insert(runs.points.end(), chosen.begin(), chosen.end());
    runs.results.insert(runs.results.end(), more.begin(), more.end());
    added += batch;
  }
}

void setProvenance(const CalibrationConfig& c, const RunBackend& backend, const Finished& done,
                   int addedCount, Provenance& p) {
  p.solver = c.solverLabel.empty() ? backend.name() : c.solverLabel;
  p.solverVersion = backend.version();
  p.engineVersion = kVersion;
  p.gitCommit = gitCommit();
  p.resolutionPreset = c.resolutionPreset;
  p.baseScenarioHash = scenarioHash(c.baseScenario);
  p.scenarioHashes = done.hashes;
  p.failedRuns = done.failed;
  p.design = c.designMethod + " " + std::to_string(c.initialRuns) + " + adaptive " +
             std::to_string(c.adaptiveRuns) + " (batch " + std::to_string(c.adaptiveBatch) +
             "), seed " + std::to_string(c.seed) +
             (addedCount ? " + " + std::to_string(addedCount) + " added runs" : "");
}

}  // namespace

ModelData calibrate(const CalibrationConfig& c, const RunBackend& backend,
                    const CalibrationOptions& opt, CalibrationStats* stats) {
  const auto t0 = std::chrono::steady_clock::now();
  const int dims = varyingCount(c);
  if (dims == 0) throw InputError("inputs", "no input varies (every range has lo == hi)");
  if (c.designMethod == "sobol" && dims > kSobolMaxDimension)
    throw InputError("design.method", "sobol supports up to " + std::to_string(kSobolMaxDimension) +
                                          " varying inputs");
  const std::string cacheDir = !opt.cacheDir.empty() ? opt.cacheDir : c.cacheDir;
  if (cacheDir.empty()) throw InputError("cache_dir", "no cache directory given");
  const RunCache cache(cacheDir);
  LocalExecutor local(backend, opt.jobs,
                      {partialRunsDir(cache.dir()), opt.checkpointWall_s, opt.progress});
  Executor& exec = opt.executor ? *opt.executor : local;
  Progress progress(opt.progress, c.initialRuns + c.adaptiveRuns);

  DesignRuns runs;
  runs.points = mapDesign(initialDesign(c, dims), c);
  progress.note(std::to_string(runs.points.size()) + " initial runs (" + c.designMethod + ", " +
                std::to_string(dims) + " varying inputs), backend " + backend.name() + ", cache " +
                cacheDir);
  runs.results = runPoints(c, runs.points, cache, exec, progress, runs.hashes);
  const int addedCount = joinAddedRuns(c, opt.addedRuns, cache, progress, runs);
  runAdaptiveRounds(c, dims, cache, exec, progress, runs);

  const Finished done = finishedRuns(runs.points, runs.results, runs.hashes);
  if (!done.failed.empty())
    progress.note(std::to_string(done.failed.size()) + " of " + std::to_string(runs.points.size()) +
                  " runs failed and are left out of the fit (provenance.failed_runs)");
  ModelData m = fitSurrogate(c, done.points, done.results);
  setProvenance(c, backend, done, addedCount, m.provenance);
  if (stats) {
    stats->runs = static_cast<int>(runs.points.size());
    stats->failedRuns = static_cast<int>(done.failed.size());
    stats->addedRuns = addedCount;
    stats->cachedRuns = progress.cachedCount();
    stats->executedRuns = progress.executedCount();
    stats->wallTime_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return m;
}

}  // namespace annulus::rom
