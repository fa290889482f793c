#include "annulus/rom/calibrate_levels.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <random>
#include <set>
#include <stdexcept>

#include "annulus/core/error.hpp"
#include "annulus/geometry/derived.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"

namespace annulus::rom {
namespace fs = std::filesystem;

namespace {

double minPairDistance(const Eigen::MatrixXd& P, const std::vector<std::size_t>& idx) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < idx.size(); ++a)
    for (std::size_t b = 0; b < a; ++b)
      d = std::min(
          d, (P.row(static_cast<Eigen::Index>(idx[a])) - P.row(static_cast<Eigen::Index>(idx[b])))
                 .norm());
  return d;
}

// Greedy farthest-point additions to `chosen` (a seeded first point when it is empty).
std::vector<std::size_t> greedyFarthest(const Eigen::MatrixXd& P, int count, std::uint64_t seed,
                                        std::vector<std::size_t> chosen) {
  const std::size_t n = static_cast<std::size_t>(P.rows());
  std::mt19937_64 rng(seed);
  if (chosen.empty()) chosen.push_back(static_cast<std::size_t>(rng() % n));
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  for (std::size_t c = 0; c + 1 < chosen.size(); ++c)
    for (std::size_t i = 0; i < n; ++i)
      nearest[i] = std::min(nearest[i], (P.row(static_cast<Eigen::Index>(i)) -
                                         P.row(static_cast<Eigen::Index>(chosen[c])))
                                            .norm());
  while (chosen.size() < static_cast<std::size_t>(count)) {
    const Eigen::RowVectorXd last = P.row(static_cast<Eigen::Index>(chosen.back()));
    std::size_t best = n;
    for (std::size_t i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], (P.row(static_cast<Eigen::Index>(i)) - last).norm());
      if (nearest[i] > 0 && (best == n || nearest[i] > nearest[best])) best = i;
    }
    if (best == n) break;  // every point coincides with a chosen one
    chosen.push_back(best);
  }
  return chosen;
}

}  // namespace

std::vector<std::size_t> nestedMaximinSubset(const Eigen::MatrixXd& P, int count,
                                             std::uint64_t seed,
                                             const std::vector<std::size_t>& keep) {
  if (count < 1 || count > P.rows() || keep.size() > static_cast<std::size_t>(count))
    throw std::invalid_argument(
        "nestedMaximinSubset: count must be in [kept points, number of points]");
  std::vector<std::size_t> chosen = greedyFarthest(P, count, seed, keep);
  std::vector<bool> in(static_cast<std::size_t>(P.rows()), false);
  for (std::size_t i : chosen) in[i] = true;
  // Exchanges: take the first swap that raises the minimum distance, until none does.
  double current = minPairDistance(P, chosen);
  for (bool improved = true; improved;) {
    improved = false;
    for (std::size_t a = keep.size(); a < chosen.size() && !improved; ++a)
      for (std::size_t j = 0; j < in.size() && !improved; ++j) {
        if (in[j]) continue;
        std::vector<std::size_t> trial = chosen;
        trial[a] = j;
        const double d = minPairDistance(P, trial);
        if (d > current * (1 + 1e-12)) {
          in[chosen[a]] = false;
          in[j] = true;
          chosen = std::move(trial);
          current = d;
          improved = true;
        }
      }
  }
  std::sort(chosen.begin(), chosen.end());
  return chosen;
}

Eigen::MatrixXd unitCoordinates(const std::vector<OperatingPoint>& points,
                                const CalibrationConfig& c) {
  const auto& fields = operatingPointFields();
  std::vector<std::size_t> varying;
  for (std::size_t i = 0; i < c.ranges.size(); ++i)
    if (c.ranges[i].hi > c.ranges[i].lo) varying.push_back(i);
  Eigen::MatrixXd U(static_cast<Eigen::Index>(points.size()),
                    static_cast<Eigen::Index>(varying.size()));
  for (std::size_t r = 0; r < points.size(); ++r)
    for (std::size_t v = 0; v < varying.size(); ++v) {
      const InputRange& g = c.ranges[varying[v]];
      const double x = points[r].*(fields[varying[v]].member);
      U(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(v)) =
          g.logSpacing ? (std::log(x) - std::log(g.lo)) / (std::log(g.hi) - std::log(g.lo))
                       : (x - g.lo) / (g.hi - g.lo);
    }
  return U;
}

std::string fineCacheDir(const CalibrationConfig& c, const std::string& coarseCacheDir) {
  if (c.levels.empty()) throw InputError("levels", "the config has no fine level");
  if (!c.levels.front().cacheDir.empty()) return c.levels.front().cacheDir;
  std::string base = coarseCacheDir;
  while (base.size() > 1 && base.back() == '/') base.pop_back();
  return base + "-" + c.levels.front().name;
}

namespace {

fs::path designRecordPath(const std::string& cacheDir) {
  return fs::path(cacheDir) / "design.json";
}

// The fine design's record: the coarse runs it was chosen from and the chosen points (every
// operating-point field; doubles round-trip exactly), so that a resumed calibration keeps it.
void writeDesignRecord(const std::string& cacheDir, const std::vector<std::string>& chosenFrom,
                       const std::vector<std::string>& hashes,
                       const std::vector<OperatingPoint>& points) {
  nlohmann::json j;
  j["chosen_from"] = chosenFrom;
  j["chosen"] = nlohmann::json::array();
  for (std::size_t i = 0; i < points.size(); ++i) {
    nlohmann::json in;
    for (const auto& f : operatingPointFields()) in[f.key] = points[i].*(f.member);
    j["chosen"].push_back({{"scenario_hash", hashes[i]}, {"inputs", in}});
  }
  fs::create_directories(cacheDir);
  const fs::path path = designRecordPath(cacheDir), tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(1) << "\n";
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

struct DesignRecord {
  std::vector<std::string> hashes;
  std::vector<OperatingPoint> points;
};

// The recorded design when it has at most `runs` points, all among `coarseHashes` (still nested).
std::optional<DesignRecord> readDesignRecord(const std::string& cacheDir, int runs,
                                             const std::vector<std::string>& coarseHashes) {
  std::ifstream in(designRecordPath(cacheDir));
  if (!in) return std::nullopt;
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    const std::set<std::string> coarse(coarseHashes.begin(), coarseHashes.end());
    DesignRecord r;
    for (const auto& e : j.at("chosen")) {
      OperatingPoint p;
      for (const auto& f : operatingPointFields())
        p.*(f.member) = e.at("inputs").at(f.key).get<double>();
      validateOperatingPoint(p);
      r.hashes.push_back(e.at("scenario_hash").get<std::string>());
      r.points.push_back(p);
      if (!coarse.count(r.hashes.back())) return std::nullopt;
    }
    if (static_cast<int>(r.points.size()) > runs) return std::nullopt;
    return r;
  } catch (const std::exception&) {
    return std::nullopt;  // a damaged record: choose again
  }
}

// The subset of the coarse runs; `kept` (a smaller recorded design) stays in it.
DesignRecord chooseDesign(const CalibrationConfig& c, const std::vector<OperatingPoint>& coarse,
                          const std::vector<std::string>& coarseHashes,
                          const std::optional<DesignRecord>& kept = std::nullopt) {
  const FidelityLevelConfig& L = c.levels.front();
  if (L.runs > static_cast<int>(coarse.size()))
    throw InputError("levels[1].runs", std::to_string(L.runs) + " fine runs, but only " +
                                           std::to_string(coarse.size()) +
                                           " coarse runs finished to nest them in");
  DesignRecord r;
  std::vector<std::size_t> keep;
  for (std::size_t k = 0; kept && k < kept->hashes.size(); ++k)
    keep.push_back(static_cast<std::size_t>(
        std::find(coarseHashes.begin(), coarseHashes.end(), kept->hashes[k]) -
        coarseHashes.begin()));
  for (std::size_t i : nestedMaximinSubset(unitCoordinates(coarse, c), L.runs, L.seed, keep)) {
    r.points.push_back(coarse[i]);
    r.hashes.push_back(coarseHashes[i]);
  }
  return r;
}

double outputValue(const RunResult& r, int k) {
  const double v[kOutputCount] = {r.frictionTorque_Nm, r.deviationAngle_deg, r.sfed_J_per_m,
                                  r.tree_J, r.contactForce_N};
  return v[k];
}

}  // namespace

FineLevelPlan fineLevelPlan(const CalibrationConfig& c, const CalibrationPlan& coarse) {
  FineLevelPlan plan;
  const FidelityLevelConfig& L = c.levels.at(0);
  plan.name = L.name;
  plan.backend = L.backend;
  plan.runs = L.runs;
  plan.cacheDir = fineCacheDir(c, coarse.cacheDir);
  std::vector<OperatingPoint> done;
  std::vector<std::string> doneHashes;
  bool complete = static_cast<int>(coarse.adaptive.size()) == coarse.adaptiveRuns;
  for (const auto* list : {&coarse.initial, &coarse.adaptive})
    for (const PlannedRun& r : *list) {
      complete = complete && r.result.has_value();
      if (r.result && r.result->failure.empty()) {
        done.push_back(r.point);
        doneHashes.push_back(r.scenarioHash);
      }
    }
  std::optional<DesignRecord> design = readDesignRecord(plan.cacheDir, L.runs, doneHashes);
  plan.designRecorded = design && static_cast<int>(design->points.size()) == L.runs;
  if (!plan.designRecorded) {
    if (complete && static_cast<int>(done.size()) >= L.runs)
      design = chooseDesign(c, done, doneHashes, design);
    else
      design.reset();
  }
  if (!design) return plan;
  const RunCache cache(plan.cacheDir, /*create=*/false);
  for (std::size_t i = 0; i < design->points.size(); ++i)
    plan.planned.push_back({design->points[i], design->hashes[i], cache.get(design->hashes[i])});
  return plan;
}

FineLevel fitFineLevel(const CalibrationConfig& c, const ModelData& coarse,
                       const std::vector<OperatingPoint>& inputs,
                       const std::vector<RunResult>& results) {
  const Model coarseModel(coarse);
  const Eigen::Index n = static_cast<Eigen::Index>(inputs.size());
  Eigen::MatrixXd X(n, kFeatureCount);
  std::vector<OutputVector> base(inputs.size()), work(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const FeatureVector z = coarseModel.normalisedFeatures(inputs[i]);
    for (int k = 0; k < kFeatureCount; ++k) X(static_cast<Eigen::Index>(i), k) = z[k];
    const Scenario s = applyOperatingPoint(coarse.baseScenario, inputs[i]);
    const FeatureParameters fp = featureParametersFromScenario(s, derive(s));
    base[i] = softStringBaseline(fp);
    work[i] = outputWorkScale(fp);
  }
  FineLevel f;
  f.inputs = inputs;
  for (int k = 0; k < kOutputCount; ++k) {
    const OutputModel& o = coarse.outputs[static_cast<std::size_t>(k)];
    FineOutputModel fo;
    Eigen::VectorXd y(n), t(n), b(n), w(n), cm(n), cs(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const std::size_t u = static_cast<std::size_t>(i);
      y(i) = outputValue(results[u], k);
      b(i) = base[u][k];
      w(i) = o.workScale(work[u], k);
      t(i) = ((y(i) - b(i)) / w(i) - o.targetMean) / o.targetScale;
      fo.observed.push_back(y(i));
      double m = 0, v = 0;
      coarseModel.gp(k).predict(X.row(i).transpose().eval().data(), m, v);
      cm(i) = m;
      cs(i) = std::sqrt(v);
    }
    GpFitOptions opts = c.gp;
    opts.seed = c.seed * 1000003ULL + 1000ULL + static_cast<std::uint64_t>(k);
    fo.cokriging = CoKriging::fit(coarseModel.gp(k), X, t, opts);
    const CoKriging ck(coarseModel.gp(k), X, t, fo.cokriging);
    Eigen::VectorXd looMean, looVar;
    ck.leaveOneOut(looMean, looVar);
    const auto toOutput = [&](const Eigen::VectorXd& mean) -> Eigen::VectorXd {
      return b.array() + w.array() * (o.targetMean + o.targetScale * mean.array());
    };
    fo.leaveOneOut =
        cvMetrics(y, toOutput(looMean), o.targetScale * w.array() * looVar.cwiseSqrt().array());
    fo.coarseOnFine = cvMetrics(y, toOutput(cm), o.targetScale * w.array() * cs.array());
    f.outputs.push_back(std::move(fo));
  }
  return f;
}

namespace {

void note(const CalibrationOptions& opt, const std::string& s) {
  if (opt.progress) *opt.progress << "[calibrate] " << s << "\n" << std::flush;
}

// Runs the fine design through the executor, using and filling the fine cache; input order.
std::vector<RunResult> runFine(const CalibrationConfig& c, const DesignRecord& design,
                               const RunCache& cache, Executor& exec, const CalibrationOptions& opt,
                               FineLevelStats& st) {
  std::vector<RunResult> results(design.points.size());
  std::vector<Scenario> pending;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < design.points.size(); ++i) {
    if (auto r = cache.get(design.hashes[i])) {
      results[i] = *r;
      ++st.cachedRuns;
    } else {
      pending.push_back(applyOperatingPoint(c.baseScenario, design.points[i]));
      index.push_back(i);
    }
  }
  note(opt, c.levels.front().name + " level: " + std::to_string(design.points.size()) + " runs (" +
                std::to_string(st.cachedRuns) + " cached), backend " + c.levels.front().backend +
                ", cache " + cache.dir());
  exec.execute(pending, [&](std::size_t j, const RunResult& r) {
    const std::string& h = design.hashes[index[j]];
    cache.put(h, r);  // persisted at once: a killed calibration resumes from here
    results[index[j]] = r;
    ++st.executedRuns;
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s run %d/%zu %s: %s; run wall %.1f s",
                  c.levels.front().name.c_str(), st.cachedRuns + st.executedRuns,
                  design.points.size(), h.substr(0, 12).c_str(),
                  r.failure.empty() ? "done" : ("FAILED: " + r.failure).c_str(), r.wallTime_s);
    note(opt, buf);
  });
  return results;
}

}  // namespace

ModelData calibrateLevels(const CalibrationConfig& c, const RunBackend& coarseBackend,
                          const RunBackend& fineBackend, const CalibrationOptions& opt,
                          Executor* fineExecutor, CalibrationStats* stats,
                          FineLevelStats* fineStats) {
  if (c.levels.size() != 1) throw InputError("levels", "expected a coarse and one fine level");
  const FidelityLevelConfig& L = c.levels.front();
  ModelData m = calibrate(c, coarseBackend, opt, stats);
  const std::string cacheDir = fineCacheDir(c, !opt.cacheDir.empty() ? opt.cacheDir : c.cacheDir);
  const RunCache cache(cacheDir);
  const std::vector<std::string>& coarseHashes = m.provenance.scenarioHashes;
  std::optional<DesignRecord> design = readDesignRecord(cacheDir, L.runs, coarseHashes);
  if (!design || static_cast<int>(design->points.size()) != L.runs) {
    design = chooseDesign(c, m.trainingInputs, coarseHashes, design);
    writeDesignRecord(cacheDir, coarseHashes, design->hashes, design->points);
  }
  LocalExecutor local(fineBackend, opt.jobs,
                      {partialRunsDir(cacheDir), opt.checkpointWall_s, opt.progress});
  FineLevelStats st;
  const std::vector<RunResult> results =
      runFine(c, *design, cache, fineExecutor ? *fineExecutor : local, opt, st);
  std::vector<OperatingPoint> points;
  std::vector<RunResult> finished;
  FineLevel failedInfo;
  std::vector<std::string> hashes;
  for (std::size_t i = 0; i < results.size(); ++i) {
    if (!results[i].failure.empty()) {
      failedInfo.failedRuns.push_back({design->hashes[i], results[i].failure});
      continue;
    }
    points.push_back(design->points[i]);
    finished.push_back(results[i]);
    hashes.push_back(design->hashes[i]);
  }
  st.runs = static_cast<int>(results.size());
  st.failedRuns = static_cast<int>(failedInfo.failedRuns.size());
  const std::size_t needed = std::max<std::size_t>(3, (results.size() + 1) / 2);
  if (points.size() < needed)
    throw std::runtime_error(std::to_string(st.failedRuns) + " of " + std::to_string(st.runs) +
                             " " + L.name + " runs failed, too few left to fit the " + L.name +
                             " level (" + std::to_string(points.size()) + " finished, " +
                             std::to_string(needed) + " needed)");
  FineLevel f = fitFineLevel(c, m, points, finished);
  f.coarseName = c.coarseLevelName;
  f.name = L.name;
  f.preset = L.preset;
  f.solver = L.solverLabel.empty() ? fineBackend.name() : L.solverLabel;
  f.solverVersion = fineBackend.version();
  f.scenarioHashes = hashes;
  f.failedRuns = failedInfo.failedRuns;
  f.design = "nested maximin " + std::to_string(L.runs) + " of " +
             std::to_string(coarseHashes.size()) + " coarse runs, seed " + std::to_string(L.seed);
  m.fine = std::move(f);
  m.schemaVersion = kSchemaVersionMultiFidelity;
  if (fineStats) *fineStats = st;
  return m;
}

}  // namespace annulus::rom
