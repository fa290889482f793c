// annulus.v1.RecomputationService: full runs of the engine (annulus/coupling/simulation.hpp) as
// long-running operations over the durable job store (service/jobs: SQLite WAL under the data
// directory, bounded queue, worker pool, cancellation, restart recovery).
#include "server/recomputation_service.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "annulus/advisory/prediction_json.hpp"
#include "annulus/core/error.hpp"
#include "annulus/coupling/run_cost.hpp"
#include "annulus/coupling/simulation.hpp"
#include "annulus/io/atomic_file.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/run/checkpoint.hpp"
#include "annulus/scenario/scenario_json.hpp"
#include "server/client_limits.hpp"
#include "server/validation.hpp"
#include "server/watch_hub.hpp"

namespace annulus::server {
namespace {

constexpr const char* kPrefix = "recomputations/";

grpc::ServerUnaryReactor* finish(grpc::CallbackServerContext* ctx, RpcTimer& timer,
                                 const grpc::Status& s) {
  timer.finish(s);
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  reactor->Finish(s);
  return reactor;
}

std::string iso(std::int64_t ms) {
  if (ms <= 0) return "";
  const std::time_t t = static_cast<std::time_t>(ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

v1::RecomputationState toProtoState(jobs::JobState s) {
  switch (s) {
    case jobs::JobState::Queued:
      return v1::RECOMPUTATION_STATE_QUEUED;
    case jobs::JobState::Running:
      return v1::RECOMPUTATION_STATE_RUNNING;
    case jobs::JobState::Succeeded:
      return v1::RECOMPUTATION_STATE_SUCCEEDED;
    case jobs::JobState::Failed:
      return v1::RECOMPUTATION_STATE_FAILED;
    case jobs::JobState::Cancelled:
      return v1::RECOMPUTATION_STATE_CANCELLED;
  }
  return v1::RECOMPUTATION_STATE_UNSPECIFIED;
}

// The operating point of a job: stored with it at submission; a job from before that is read
// back from its scenario (a scenario without a fluid block has no operating point).
void pointToProto(const nlohmann::json& spec, v1::Recomputation* out) {
  OperatingPoint p;
  if (spec.contains("point") && spec["point"].is_object()) {
    for (const auto& f : rom::operatingPointFields())
      if (spec["point"].contains(f.key)) p.*(f.member) = spec["point"][f.key].get<double>();
  } else {
    const Scenario s = loadScenarioText(spec.value("scenario_yaml", ""), "scenario_yaml");
    if (!s.fluid) return;
    p = rom::operatingPointOf(s);
  }
  toProto(p, out->mutable_point());
}

nlohmann::json pointToJson(const OperatingPoint& p) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : rom::operatingPointFields()) j[f.key] = p.*(f.member);
  return j;
}

// annulus_recomputations{state}: the job states in lowercase, as the alerts and dashboards query.
std::string stateLabel(jobs::JobState s) {
  std::string l = jobs::toString(s);
  for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return l;
}

const prometheus::Histogram::BucketBoundaries& durationBuckets_s() {
  static const prometheus::Histogram::BucketBoundaries b = {1,   5,   15,   30,   60,  120,
                                                            300, 900, 1800, 3600, 7200};
  return b;
}

void toProto(const jobs::JobRecord& r, v1::Recomputation* out) {
  out->set_name(kPrefix + r.id);
  out->set_state(toProtoState(r.state));
  out->set_progress(r.progress);
  out->set_eta_s(r.eta_s < 0 ? 0.0 : r.eta_s);
  out->set_create_time(iso(r.createdAt_ms));
  out->set_start_time(iso(r.startedAt_ms));
  out->set_end_time(iso(r.finishedAt_ms));
  out->set_summary_json(r.state == jobs::JobState::Succeeded ? r.resultJson : r.partialJson);
  out->set_error(r.error);
  out->set_attempts(r.attempts);
  try {
    const nlohmann::json spec = nlohmann::json::parse(r.specJson);
    out->set_fidelity(spec.value("fidelity", "calibration"));
    out->set_fluid_model(spec.value("fluid_model", "two-way"));
    out->set_scenario_yaml(spec.value("scenario_yaml", ""));
    pointToProto(spec, out);
  } catch (...) {
  }
  out->set_executor("local");
  const std::string& figures = r.state == jobs::JobState::Succeeded ? r.resultJson : r.partialJson;
  if (!figures.empty()) {
    try {
      const nlohmann::json j = nlohmann::json::parse(figures);
      if (j.contains("executor") && j["executor"].is_object()) {
        out->set_executor(j["executor"].value("kind", "local"));
        out->set_slurm_job_id(j["executor"].value("slurm_job_id", ""));
      }
    } catch (...) {
    }
  }
}

Fidelity parseFidelity(const std::string& v, ProblemList& pl) {
  if (v.empty()) return Fidelity::Calibration;
  if (const auto f = fidelityFromString(v)) return *f;
  std::string msg = "'";  // appended: GCC 12 reports a false -Wrestrict on chained operator+
  msg.append(shorten(v, 64)).append("' is not one of ").append(fidelityNames());
  pl.add("recomputation.fidelity", std::move(msg));
  return Fidelity::Calibration;
}

}  // namespace

RecomputationServiceImpl::RecomputationServiceImpl(const ServerConfig& config, ModelStore& models,
                                                   Metrics& metrics, ClientLimiter& limiter)
    : config_(config), models_(models), metrics_(metrics), limiter_(limiter) {
  store_ = std::make_unique<jobs::JobStore>(
      (config_.dataDir.empty() ? std::string("./var") : config_.dataDir) + "/recomputations.db");
  jobs::QueueOptions qo;
  qo.workers = std::max(1, config_.recomputationWorkers);
  qo.capacity = std::max(1, config_.recomputationQueueCapacity);
  qo.niceness = config_.recomputationNiceness;
  qo.onStateChange = [this](const jobs::JobRecord& r) {
    refreshGauges();
    if (watches_) watches_->notify();
    if (jobs::isTerminal(r.state) && r.startedAt_ms > 0 && r.finishedAt_ms >= r.startedAt_ms)
      metrics_.recomputationDuration.Add({{"state", stateLabel(r.state)}}, durationBuckets_s())
          .Observe((r.finishedAt_ms - r.startedAt_ms) / 1000.0);
  };
  if (config_.recomputationExecutor == "slurm") {
    jobs::SlurmConfig sc = config_.slurm;
    if (sc.sharedDir.empty())
      sc.sharedDir = (config_.dataDir.empty() ? std::string("./var") : config_.dataDir) + "/slurm";
    slurm_ = std::make_unique<jobs::SlurmClient>(sc);
  }
  queue_ = std::make_unique<jobs::JobQueue>(
      *store_, [this](const jobs::JobRecord& j, jobs::JobContext& ctx) { return run(j, ctx); }, qo);
  // The duration series exist from the start (zero counts), one per terminal state.
  for (jobs::JobState st :
       {jobs::JobState::Succeeded, jobs::JobState::Failed, jobs::JobState::Cancelled})
    metrics_.recomputationDuration.Add({{"state", stateLabel(st)}}, durationBuckets_s());
  watches_ = std::make_unique<WatchHub>(
      *store_, [](const jobs::JobRecord& r, v1::Recomputation* out) { toProto(r, out); });
  queue_->start();
  refreshGauges();
}

RecomputationServiceImpl::~RecomputationServiceImpl() { shutdown(); }

void RecomputationServiceImpl::shutdown() {
  // Watches first: they end with UNAVAILABLE at once, so that the server's shutdown does not
  // wait on them; then the workers (a running job stays RUNNING and is re-queued at restart).
  stopping_ = true;  // an interrupted run keeps its checkpoints
  watches_->shutdown();
  queue_->shutdown();
}

std::string RecomputationServiceImpl::dashboardJson() const {
  const std::int64_t now_ms = jobs::nowMillis();
  nlohmann::json running = nlohmann::json::array(), queued = nlohmann::json::array();
  auto figures = [](const jobs::JobRecord& r) {
    try {
      return r.partialJson.empty() ? nlohmann::json::object()
                                   : nlohmann::json::parse(r.partialJson);
    } catch (const std::exception&) {
      return nlohmann::json::object();
    }
  };
  std::string next;
  for (const auto& r : store_->list(jobs::JobState::Running, 100, "", &next)) {
    const nlohmann::json partial = figures(r);
    nlohmann::json j = {
        {"name", kPrefix + r.id},
        {"attempts", r.attempts},
        {"progress", r.progress},
        {"start_time", iso(r.startedAt_ms)},
        {"elapsed_s", r.startedAt_ms > 0 ? (now_ms - r.startedAt_ms) / 1000.0 : 0.0},
        {"executor", "local"}};
    // The engine's ETA: the rate of the last quarter of the output intervals done, not the mean
    // since the start (annulus/run/simulation.hpp progressEta_s). null until it is known.
    const bool etaKnown = r.eta_s > 0 || (r.eta_s == 0 && r.progress > 0);
    j["eta_s"] = etaKnown ? nlohmann::json(r.eta_s) : nlohmann::json(nullptr);
    j["finish_time"] = j["eta_s"].is_number()
                           ? nlohmann::json(iso(now_ms + static_cast<std::int64_t>(1000 * r.eta_s)))
                           : nlohmann::json(nullptr);
    if (partial.contains("time_s")) j["simulated_time_s"] = partial["time_s"];
    if (partial.contains("resumed_from")) j["resumed_from"] = partial["resumed_from"];
    if (partial.contains("executor") && partial["executor"].is_object()) {
      j["executor"] = partial["executor"].value("kind", "local");
      if (partial["executor"].contains("slurm_job_id"))
        j["slurm_job_id"] = partial["executor"]["slurm_job_id"];
    }
    running.push_back(std::move(j));
  }
  for (const auto& r : store_->list(jobs::JobState::Queued, 100, "", &next))
    queued.push_back(nlohmann::json{
        {"name", kPrefix + r.id}, {"attempts", r.attempts}, {"create_time", iso(r.createdAt_ms)}});
  return nlohmann::json({{"running", running},
                         {"queued", queued},
                         {"queued_total", store_->count(jobs::JobState::Queued)}})
      .dump();
}

void RecomputationServiceImpl::refreshGauges() {
  for (jobs::JobState s :
       {jobs::JobState::Queued, jobs::JobState::Running, jobs::JobState::Succeeded,
        jobs::JobState::Failed, jobs::JobState::Cancelled})
    metrics_.recomputations.Add({{"state", stateLabel(s)}}).Set(store_->count(s));
}

jobs::JobOutcome RecomputationServiceImpl::run(const jobs::JobRecord& job, jobs::JobContext& ctx) {
  const nlohmann::json spec = nlohmann::json::parse(job.specJson);
  Scenario s = loadScenarioText(spec.at("scenario_yaml").get<std::string>(), "scenario_yaml");
  ProblemList pl;
  const Fidelity fidelity = parseFidelity(spec.value("fidelity", ""), pl);
  const std::string fluidModel = spec.value("fluid_model", "two-way");
  try {
    nlohmann::json summary;
    if (slurm_) {
      // One MPI rank per strip of the scenario the run will use (slurm_max_tasks at most).
      const Scenario applied = applyFidelity(s, fidelity);
      const bool twoWay = fluidCouplingFromString(fluidModel).value_or(FluidCoupling::TwoWay) ==
                          FluidCoupling::TwoWay;
      const int tasks = jobs::recomputationTasks(applied.fluid ? applied.fluid->strips : 0, twoWay,
                                                 slurm_->config().maxTasks);
      summary = nlohmann::json::parse(runOnSlurm(job, ctx, toString(fidelity), fluidModel, tasks));
    } else {
      summary = nlohmann::json::parse(runLocally(job, ctx, applyFidelity(s, fidelity), fluidModel));
      summary["executor"] = {{"kind", "local"}};
    }
    // The model's prediction at the same point, beside the run, so the caller sees how far off it
    // was.
    if (auto m = models_.current(); m && s.fluid) {
      try {
        summary["model_prediction_at_point"] = nlohmann::json::parse(
            predictionToJsonText(m->advisor->predict(rom::operatingPointOf(s))));
        summary["model_prediction_at_point"]["model"] = m->info.name + "@" + m->info.version;
      } catch (const std::exception& e) {
        summary["model_prediction_at_point"] = {{"error", e.what()}};
      }
    }
    return {true, summary.dump(), ""};
  } catch (const std::exception& e) {
    return {false, "", e.what()};
  }
}

std::filesystem::path RecomputationServiceImpl::localRunDir(const std::string& id) const {
  return std::filesystem::path(config_.dataDir.empty() ? std::string("./var") : config_.dataDir) /
         "recomputations" / id;
}

std::string RecomputationServiceImpl::runLocally(const jobs::JobRecord& job, jobs::JobContext& ctx,
                                                 const Scenario& s, const std::string& fluidModel) {
  SimulationOptions o;
  o.coupling = fluidCouplingFromString(fluidModel).value_or(FluidCoupling::TwoWay);
  o.cancelled = ctx.cancelled;
  o.threads = config_.recomputationThreads > 0
                  ? config_.recomputationThreads
                  : std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
  // Checkpoints by wall time; a later attempt (a restart, a kill -9) continues from the newest.
  o.outDir = localRunDir(job.id).string();
  o.checkpointWall_s = config_.recomputationCheckpointWall_s;
  o.resume = run::newestCheckpointHeader(o.outDir).has_value();
  nlohmann::json resumed;  // where this attempt resumed, in every partial figure set after it
  o.resumed = [&](double frac, double t_s) {
    resumed = {{"attempt", job.attempts}, {"fraction", frac}, {"time_s", t_s}};
    ctx.progress(frac, -1.0, nlohmann::json{{"resumed_from", resumed}}.dump());  // ETA unknown yet
  };
  o.progress = [&](double frac, double, double eta, const std::string& partial) {
    if (resumed.is_null()) return ctx.progress(frac, eta, partial);
    nlohmann::json p = nlohmann::json::parse(partial);
    p["resumed_from"] = resumed;
    ctx.progress(frac, eta, p.dump());
  };
  nlohmann::json summary;
  try {
    try {
      summary = nlohmann::json::parse(runSimulation(s, o));
    } catch (const InputError& e) {
      if (!o.resume) throw;
      // A checkpoint of another engine version or scenario: the run starts again.
      std::fprintf(stderr, "annulus serve: recomputation %s starts again: %s\n", job.id.c_str(),
                   e.what());
      run::removeCheckpoints(o.outDir);
      o.resume = false;
      summary = nlohmann::json::parse(runSimulation(s, o));
    }
  } catch (const std::exception&) {
    if (ctx.cancelled() && !stopping_) run::removeCheckpoints(o.outDir);  // cancelled by a caller
    throw;
  }
  run::removeCheckpoints(o.outDir);
  if (!resumed.is_null()) summary["resumed_from"] = resumed;
  summary["executor"] = {{"kind", "local"}};
  return summary.dump();
}

namespace {

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The last "simulate: t = 0.1000 / 0.300 s ( 33.3%), wall 1.2 s, ETA 2.4 s" of a job's stderr.
bool parseProgressLine(const std::string& text, double& t, double& fraction, double& eta) {
  const auto at = text.rfind("simulate: t = ");
  if (at == std::string::npos) return false;
  const std::string line = text.substr(at);
  const auto open = line.find('('), pct = line.find("%)"), e = line.find("ETA ");
  if (open == std::string::npos || pct == std::string::npos || e == std::string::npos || pct < open)
    return false;
  try {
    t = std::stod(line.substr(14));
    fraction = std::stod(line.substr(open + 1, pct - open - 1)) / 100.0;
    eta = std::stod(line.substr(e + 4));
  } catch (const std::exception&) {
    return false;
  }
  return std::isfinite(t) && std::isfinite(fraction) && std::isfinite(eta);
}

// "annulus: resuming from FILE at t = 0.5 s (10 of 20 outputs)", the line `annulus simulate
// --resume` prints once it has read its checkpoint.
bool parseResumeLine(const std::string& text, double& t, double& fraction) {
  const auto at = text.rfind("annulus: resuming from ");
  if (at == std::string::npos) return false;
  const std::string line = text.substr(at, text.find('\n', at) - at);
  const auto tAt = line.rfind(" at t = "), open = line.rfind('('), of = line.rfind(" of ");
  if (tAt == std::string::npos || open == std::string::npos || of == std::string::npos || of < open)
    return false;
  try {
    t = std::stod(line.substr(tAt + 8));
    const double done = std::stod(line.substr(open + 1)), all = std::stod(line.substr(of + 4));
    fraction = all > 0 ? done / all : 0.0;
  } catch (const std::exception&) {
    return false;
  }
  return std::isfinite(t) && std::isfinite(fraction);
}

std::string fileHead(const std::filesystem::path& p, std::size_t maxBytes) {
  std::ifstream in(p, std::ios::binary);
  std::string text(maxBytes, '\0');
  in.read(text.data(), static_cast<std::streamsize>(maxBytes));
  text.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return text;
}

}  // namespace

// Where a recomputation's Slurm job keeps its files, under the shared directory.
struct SlurmJobFiles {
  std::filesystem::path dir, idFile, summaryFile, errFile;
  explicit SlurmJobFiles(std::filesystem::path d)
      : dir(std::move(d)),
        idFile(dir / "slurm_job_id"),
        summaryFile(dir / "out" / "summary.json"),
        errFile(dir / "stderr.txt") {}
};

std::string RecomputationServiceImpl::attachOrSubmitSlurmJob(const jobs::JobRecord& job,
                                                             const SlurmJobFiles& f,
                                                             const std::string& fidelity,
                                                             const std::string& fluidModel,
                                                             int tasks) {
  namespace fs = std::filesystem;
  // After a server restart: re-attach to the Slurm job when it is still queued or running, or take
  // its result when it finished meanwhile.
  if (fs::exists(f.idFile)) {
    const std::string previous = readText(f.idFile);
    const jobs::SlurmJobStatus st = slurm_->status(previous);
    if (st.state == jobs::SlurmState::Pending || st.state == jobs::SlurmState::Running)
      return previous;
    if ((st.state == jobs::SlurmState::Completed || st.state == jobs::SlurmState::Unknown) &&
        fs::exists(f.summaryFile))
      return previous;
  }
  fs::remove(f.summaryFile);
  io::writeFileAtomically(
      f.dir / "scenario.yaml",
      nlohmann::json::parse(job.specJson).at("scenario_yaml").get<std::string>());
  // Checkpointed by wall time like a local run; a requeued job resumes from its checkpoint.
  jobs::RecomputationJobScript script;
  script.annulus = slurm_->annulusBinary();
  script.scenarioPath = (f.dir / "scenario.yaml").string();
  script.outDir = (f.dir / "out").string();
  script.fidelity = fidelity;
  script.fluidModel = fluidModel;
  script.tasks = tasks;
  script.cpusPerTask = slurm_->config().cpusPerTask;
  script.checkpointWall_s = config_.recomputationCheckpointWall_s;
  jobs::writeRecomputationScript((f.dir / "job.sh").string(), script);
  const std::string slurmId =
      slurm_->submit((f.dir / "job.sh").string(), "annulus-recomputation-" + job.id,
                     (f.dir / "stdout.txt").string(), f.errFile.string(), tasks);
  io::writeFileAtomically(f.idFile, slurmId);
  return slurmId;
}

namespace {

// The finished Slurm job's summary.json with the executor and, when it resumed from a
// checkpoint, where (the resume line at the head of its stderr); its checkpoints removed.
std::string finishedSlurmSummary(const SlurmJobFiles& f, const std::string& slurmId,
                                 const nlohmann::json& executor, nlohmann::json resumed,
                                 int attempts) {
  namespace fs = std::filesystem;
  if (!fs::exists(f.summaryFile))
    throw std::runtime_error("Slurm job " + slurmId + " completed without writing " +
                             f.summaryFile.string() + ": " + jobs::fileTail(f.errFile.string()));
  nlohmann::json summary = nlohmann::json::parse(readText(f.summaryFile));
  summary["executor"] = executor;
  if (resumed.is_null()) {
    double t = 0, frac = 0;
    if (parseResumeLine(fileHead(f.errFile, 16384), t, frac))
      resumed = {{"attempt", attempts}, {"fraction", frac}, {"time_s", t}};
  }
  if (!resumed.is_null()) summary["resumed_from"] = resumed;
  run::removeCheckpoints(f.dir / "out");
  return summary.dump();
}

// The progress of a running Slurm job from its stderr: where it resumed (looked for once per
// start of the job: a requeue starts it again) and its latest progress line.
struct SlurmProgress {
  nlohmann::json resumed;
  int resumeLookedAt = -1;
  double lastProgress = -1.0;

  void update(const SlurmJobFiles& f, const jobs::SlurmJobStatus& st, int attempts,
              const nlohmann::json& executor, jobs::JobContext& ctx) {
    double t = 0, frac = 0, eta = 0;
    if (resumeLookedAt != st.restarts || resumed.is_null()) {
      if (resumeLookedAt != st.restarts) resumed = nullptr;
      resumeLookedAt = st.restarts;
      if (parseResumeLine(fileHead(f.errFile, 16384), t, frac)) {
        resumed = {{"attempt", attempts},
                   {"slurm_restarts", st.restarts},
                   {"fraction", frac},
                   {"time_s", t}};
        lastProgress = frac;
        ctx.progress(frac, -1.0,
                     nlohmann::json({{"executor", executor}, {"resumed_from", resumed}}).dump());
      }
    }
    if (parseProgressLine(jobs::fileTail(f.errFile.string(), 400), t, frac, eta) &&
        frac != lastProgress) {
      lastProgress = frac;
      nlohmann::json partial = {{"executor", executor}, {"time_s", t}};
      if (!resumed.is_null()) partial["resumed_from"] = resumed;
      ctx.progress(frac, eta, partial.dump());
    }
  }
};

}  // namespace

std::string RecomputationServiceImpl::runOnSlurm(const jobs::JobRecord& job, jobs::JobContext& ctx,
                                                 const std::string& fidelity,
                                                 const std::string& fluidModel, int tasks) {
  namespace fs = std::filesystem;
  const SlurmJobFiles f(fs::path(slurm_->config().sharedDir) / "recomputations" / job.id);
  fs::create_directories(f.dir);
  const std::string slurmId = attachOrSubmitSlurmJob(job, f, fidelity, fluidModel, tasks);
  const nlohmann::json executor = {
      {"kind", "slurm"}, {"slurm_job_id", slurmId}, {"slurm_tasks", tasks}};
  ctx.progress(0.0, -1.0, nlohmann::json({{"executor", executor}}).dump());
  SlurmProgress progress;
  constexpr std::chrono::seconds kRequeueGrace{3};
  bool endSeen = false;
  std::chrono::steady_clock::time_point endSeenAt;
  for (;;) {
    if (ctx.cancelled()) {
      const auto now = store_->get(job.id);
      if (now && now->cancelRequested) {
        slurm_->cancel(slurmId);
        run::removeCheckpoints(f.dir / "out");
        throw std::runtime_error("cancelled; scancel " + slurmId);
      }
      throw std::runtime_error("the server is stopping; Slurm job " + slurmId +
                               " keeps running and is re-attached at restart");
    }
    const jobs::SlurmJobStatus st = slurm_->status(slurmId);
    if (st.state == jobs::SlurmState::Completed ||
        (st.state == jobs::SlurmState::Unknown && fs::exists(f.summaryFile)))
      return finishedSlurmSummary(f, slurmId, executor, progress.resumed, job.attempts);
    const bool live =
        st.state == jobs::SlurmState::Pending || st.state == jobs::SlurmState::Running;
    if (live) {
      endSeen = false;
    } else if (!endSeen) {
      // A requeue (scontrol requeue, a preemption, a node failure) can show the job FAILED for
      // a moment before it is PENDING again: it is the end only if it still is a little later.
      endSeen = true;
      endSeenAt = std::chrono::steady_clock::now();
    }
    if (!live && std::chrono::steady_clock::now() - endSeenAt < kRequeueGrace) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    if (!live) {
      const std::string why = jobs::fileTail(f.errFile.string());
      throw std::runtime_error("Slurm job " + slurmId + " " +
                               (st.state == jobs::SlurmState::Unknown
                                    ? "vanished (" + st.reason + ")"
                                    : "ended " + st.rawState + " (exit " + st.exitCode + ")") +
                               (why.empty() ? "" : ": " + why));
    }
    if (st.state == jobs::SlurmState::Running) progress.update(f, st, job.attempts, executor, ctx);
    std::this_thread::sleep_for(std::chrono::duration<double>(slurm_->config().pollInterval_s));
  }
}

grpc::Status RecomputationServiceImpl::authorize(const grpc::CallbackServerContext& ctx,
                                                 bool mutating) const {
  return authorizeCall(ctx, config_.auth, config_.bearerToken, mutating);
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::SubmitRecomputation(
    grpc::CallbackServerContext* ctx, const v1::SubmitRecomputationRequest* req,
    v1::Recomputation* resp) {
  RpcTimer timer(metrics_.submitRecomputation);
  if (grpc::Status auth = authorize(*ctx, true); !auth.ok()) return finish(ctx, timer, auth);
  try {
    ProblemList pl;
    const v1::Recomputation& r = req->recomputation();
    Scenario s;
    if (!r.scenario_yaml().empty()) {
      s = loadScenarioText(r.scenario_yaml(), "recomputation.scenario_yaml");
    } else {
      const auto m = models_.current();
      if (!m)
        return finish(
            ctx, timer,
            {grpc::StatusCode::FAILED_PRECONDITION, "no model loaded: give scenario_yaml"});
      if (!r.has_point()) pl.add("recomputation.point", "give an operating point or scenario_yaml");
      const OperatingPoint p = toOperatingPoint(r.point(), "recomputation.point.", pl);
      pl.throwIfAny();
      s = rom::applyOperatingPoint(m->advisor->model().data().baseScenario, p);
    }
    const Fidelity f = parseFidelity(r.fidelity(), pl);
    const std::string fluidModel = r.fluid_model().empty() ? "two-way" : r.fluid_model();
    if (!fluidCouplingFromString(fluidModel)) {
      std::string msg = "'";
      msg.append(shorten(fluidModel, 64)).append("' is not one of ").append(fluidCouplingNames());
      pl.add("recomputation.fluid_model", std::move(msg));
    }
    checkRunCost(applyFidelity(s, f), pl);
    if (req->request_id().size() > 200) pl.add("request_id", "longer than 200 characters");
    pl.throwIfAny();
    // The resolved scenario as JSON text (JSON is YAML, and the loader reads it back unchanged).
    const std::string yaml =
        !r.scenario_yaml().empty() ? r.scenario_yaml() : scenarioToJsonText(s, false);
    nlohmann::json spec = {
        {"scenario_yaml", yaml}, {"fidelity", toString(f)}, {"fluid_model", fluidModel}};
    if (s.fluid) spec["point"] = pointToJson(rom::operatingPointOf(s));
    bool created = false;
    const jobs::JobRecord rec = queue_->submit(spec.dump(), req->request_id(), &created);
    toProto(rec, resp);
    return finish(ctx, timer, grpc::Status::OK);
  } catch (const InputError& e) {
    return finish(ctx, timer, invalidArgument(e));
  } catch (const jobs::QueueFull& e) {
    return finish(ctx, timer, {grpc::StatusCode::RESOURCE_EXHAUSTED, e.what()});
  } catch (const std::exception& e) {
    return finish(ctx, timer, {grpc::StatusCode::INTERNAL, e.what()});
  }
}

std::optional<jobs::JobRecord> RecomputationServiceImpl::find(const std::string& name,
                                                              grpc::Status& status) const {
  if (name.rfind(kPrefix, 0) != 0) {
    status = {grpc::StatusCode::INVALID_ARGUMENT,
              "name '" + shorten(name, 120) + "' is not of the form recomputations/{id}"};
    return std::nullopt;
  }
  auto r = store_->get(name.substr(std::char_traits<char>::length(kPrefix)));
  if (!r)
    status = {grpc::StatusCode::NOT_FOUND, "no recomputation named '" + shorten(name, 120) + "'"};
  return r;
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::GetRecomputation(
    grpc::CallbackServerContext* ctx, const v1::GetRecomputationRequest* req,
    v1::Recomputation* resp) {
  RpcTimer timer(metrics_.getRecomputation);
  if (grpc::Status auth = authorize(*ctx, false); !auth.ok()) return finish(ctx, timer, auth);
  grpc::Status st;
  const auto r = find(req->name(), st);
  if (!r) return finish(ctx, timer, st);
  toProto(*r, resp);
  return finish(ctx, timer, grpc::Status::OK);
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::ListRecomputations(
    grpc::CallbackServerContext* ctx, const v1::ListRecomputationsRequest* req,
    v1::ListRecomputationsResponse* resp) {
  RpcTimer timer(metrics_.listRecomputations);
  if (grpc::Status auth = authorize(*ctx, false); !auth.ok()) return finish(ctx, timer, auth);
  if (req->page_size() < 0 || req->page_size() > 1000)
    return finish(ctx, timer, {grpc::StatusCode::INVALID_ARGUMENT, "page_size: allowed 0..1000"});
  std::optional<jobs::JobState> filter;
  switch (req->state()) {
    case v1::RECOMPUTATION_STATE_UNSPECIFIED:
      break;
    case v1::RECOMPUTATION_STATE_QUEUED:
      filter = jobs::JobState::Queued;
      break;
    case v1::RECOMPUTATION_STATE_RUNNING:
      filter = jobs::JobState::Running;
      break;
    case v1::RECOMPUTATION_STATE_SUCCEEDED:
      filter = jobs::JobState::Succeeded;
      break;
    case v1::RECOMPUTATION_STATE_FAILED:
      filter = jobs::JobState::Failed;
      break;
    case v1::RECOMPUTATION_STATE_CANCELLED:
      filter = jobs::JobState::Cancelled;
      break;
    default:
      return finish(ctx, timer, {grpc::StatusCode::INVALID_ARGUMENT, "state: unknown value"});
  }
  try {
    std::string next;
    for (const auto& r : store_->list(filter, req->page_size() == 0 ? 100 : req->page_size(),
                                      req->page_token(), &next))
      toProto(r, resp->add_recomputations());
    resp->set_next_page_token(next);
    return finish(ctx, timer, grpc::Status::OK);
  } catch (const std::invalid_argument& e) {
    return finish(ctx, timer, {grpc::StatusCode::INVALID_ARGUMENT, shorten(e.what(), 240)});
  }
}

grpc::ServerUnaryReactor* RecomputationServiceImpl::CancelRecomputation(
    grpc::CallbackServerContext* ctx, const v1::CancelRecomputationRequest* req,
    v1::Recomputation* resp) {
  RpcTimer timer(metrics_.cancelRecomputation);
  if (grpc::Status auth = authorize(*ctx, true); !auth.ok()) return finish(ctx, timer, auth);
  grpc::Status st;
  const auto r = find(req->name(), st);
  if (!r) return finish(ctx, timer, st);
  if (!jobs::isTerminal(r->state)) {
    queue_->cancel(r->id);
    if (!slurm_ && r->state == jobs::JobState::Queued) run::removeCheckpoints(localRunDir(r->id));
  }
  toProto(*store_->get(r->id), resp);
  return finish(ctx, timer, grpc::Status::OK);
}

namespace {
class WatchRefusal final : public grpc::ServerWriteReactor<v1::Recomputation> {
 public:
  explicit WatchRefusal(const grpc::Status& s) { Finish(s); }
  void OnDone() override { delete this; }
};
}  // namespace

grpc::ServerWriteReactor<v1::Recomputation>* RecomputationServiceImpl::WatchRecomputation(
    grpc::CallbackServerContext* ctx, const v1::WatchRecomputationRequest* req) {
  // The timer lives as long as the watch: the hub's onDone records how it ended.
  auto timer = std::make_shared<RpcTimer>(metrics_.watchRecomputation);
  auto refuse = [&](const grpc::Status& s) {
    timer->finish(s);
    return new WatchRefusal(s);
  };
  if (grpc::Status auth = authorize(*ctx, false); !auth.ok()) return refuse(auth);
  grpc::Status st;
  const auto r = find(req->name(), st);
  if (!r) return refuse(st);
  // The slot is given back when the call ends (server/interceptors.hpp).
  if (!limiter_.acquire(static_cast<grpc::ServerContextBase*>(ctx), ClientLimiter::Kind::Watch,
                        ctx->peer()))
    return refuse({grpc::StatusCode::RESOURCE_EXHAUSTED,
                   "too many concurrent WatchRecomputation calls from this client (at most " +
                       std::to_string(config_.maxWatchesPerClient) + ", and " +
                       std::to_string(config_.maxWatches) + " in all)"});
  return watches_->open(r->id, [timer] { timer->finish(grpc::Status::OK); });
}

}  // namespace annulus::server
