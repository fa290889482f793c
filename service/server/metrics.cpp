#include "server/metrics.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace annulus::server {
namespace {

const char* codeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK:
      return "OK";
    case grpc::StatusCode::CANCELLED:
      return "Canceled";
    case grpc::StatusCode::UNKNOWN:
      return "Unknown";
    case grpc::StatusCode::INVALID_ARGUMENT:
      return "InvalidArgument";
    case grpc::StatusCode::DEADLINE_EXCEEDED:
      return "DeadlineExceeded";
    case grpc::StatusCode::NOT_FOUND:
      return "NotFound";
    case grpc::StatusCode::ALREADY_EXISTS:
      return "AlreadyExists";
    case grpc::StatusCode::PERMISSION_DENIED:
      return "PermissionDenied";
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
      return "ResourceExhausted";
    case grpc::StatusCode::FAILED_PRECONDITION:
      return "FailedPrecondition";
    case grpc::StatusCode::ABORTED:
      return "Aborted";
    case grpc::StatusCode::OUT_OF_RANGE:
      return "OutOfRange";
    case grpc::StatusCode::UNIMPLEMENTED:
      return "Unimplemented";
    case grpc::StatusCode::INTERNAL:
      return "Internal";
    case grpc::StatusCode::UNAVAILABLE:
      return "Unavailable";
    case grpc::StatusCode::DATA_LOSS:
      return "DataLoss";
    case grpc::StatusCode::UNAUTHENTICATED:
      return "Unauthenticated";
    default:
      return "Unknown";
  }
}

}  // namespace

const prometheus::Histogram::BucketBoundaries& Metrics::latencyBuckets_s() {
  // 50 us .. 10 s: Predict lives in the first buckets, a reload or a stream in the last.
  static const prometheus::Histogram::BucketBoundaries b = {
      0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025,
      0.05,    0.1,    0.25,    0.5,    1.0,   2.5,    5.0,   10.0};
  return b;
}

MethodMetrics::MethodMetrics(Metrics& metrics, std::string service, std::string method,
                             std::string type)
    : metrics_(metrics),
      service_(std::move(service)),
      method_(std::move(method)),
      type_(std::move(type)) {
  const prometheus::Labels base = {
      {"grpc_service", service_}, {"grpc_method", method_}, {"grpc_type", type_}};
  started_ = &metrics_.grpcStarted.Add(base);
  prometheus::Labels ok = base;
  ok["grpc_code"] = "OK";
  handledOk_ = &metrics_.grpcHandled.Add(ok);
  handling_ = &metrics_.grpcHandling.Add(base, Metrics::latencyBuckets_s());
}

void MethodMetrics::started() {
  if (type_ == "unary") ++metrics_.inFlight_;
  started_->Increment();
}

void MethodMetrics::handled(grpc::StatusCode code, double seconds) {
  if (code == grpc::StatusCode::OK) {
    handledOk_->Increment();
  } else {
    // Family::Add returns the existing series for known labels; at most 17 codes per method.
    metrics_.grpcHandled
        .Add({{"grpc_service", service_},
              {"grpc_method", method_},
              {"grpc_type", type_},
              {"grpc_code", codeName(code)}})
        .Increment();
  }
  handling_->Observe(seconds);
  if (type_ == "unary") --metrics_.inFlight_;
}

Metrics::Metrics()
    : registry_(std::make_shared<prometheus::Registry>()),
      grpcStarted(prometheus::BuildCounter()
                      .Name("grpc_server_started_total")
                      .Help("Total number of RPCs started on the server.")
                      .Register(*registry_)),
      grpcHandled(
          prometheus::BuildCounter()
              .Name("grpc_server_handled_total")
              .Help(
                  "Total number of RPCs completed on the server, regardless of success or failure.")
              .Register(*registry_)),
      grpcHandling(prometheus::BuildHistogram()
                       .Name("grpc_server_handling_seconds")
                       .Help("Histogram of response latency (seconds) of gRPC that had been "
                             "application-level handled by the server.")
                       .Register(*registry_)),
      predictDuration(prometheus::BuildHistogram()
                          .Name("annulus_predict_duration_seconds")
                          .Help("Time the reduced-order model took for one prediction, seconds.")
                          .Register(*registry_)),
      predictions(prometheus::BuildCounter()
                      .Name("annulus_predictions_total")
                      .Help("Predictions answered (Predict and streamed advisories).")
                      .Register(*registry_)),
      outOfEnvelope(
          prometheus::BuildCounter()
              .Name("annulus_out_of_envelope_total")
              .Help("Predictions whose operating point was outside the calibrated envelope.")
              .Register(*registry_)),
      resonanceRisk(prometheus::BuildCounter()
                        .Name("annulus_resonance_risk_total")
                        .Help("Predictions by lateral resonance risk level.")
                        .Register(*registry_)),
      recomputations(prometheus::BuildGauge()
                         .Name("annulus_recomputations")
                         .Help("Recomputation jobs in the durable job store by state (queued, "
                               "running, succeeded, failed, cancelled).")
                         .Register(*registry_)),
      recomputationDuration(prometheus::BuildHistogram()
                                .Name("annulus_recomputation_duration_seconds")
                                .Help("Wall time of finished recomputation jobs, seconds.")
                                .Register(*registry_)),
      modelInfo(prometheus::BuildGauge()
                    .Name("annulus_model_info")
                    .Help("The active model: 1 for its name and version.")
                    .Register(*registry_)),
      modelReloads(prometheus::BuildCounter()
                       .Name("annulus_model_reloads_total")
                       .Help("Model loads and reloads by result.")
                       .Register(*registry_)),
      telemetryFrames(prometheus::BuildCounter()
                          .Name("annulus_telemetry_frames_total")
                          .Help("Telemetry frames received, by source (grpc: StreamAdvisories).")
                          .Register(*registry_)),
      predict(*this, "annulus.v1.AdvisoryService", "Predict", "unary"),
      recommend(*this, "annulus.v1.AdvisoryService", "Recommend", "unary"),
      streamAdvisories(*this, "annulus.v1.AdvisoryService", "StreamAdvisories", "bidi_stream"),
      estimateFriction(*this, "annulus.v1.AdvisoryService", "EstimateFriction", "unary"),
      listModels(*this, "annulus.v1.AdvisoryService", "ListModels", "unary"),
      getModel(*this, "annulus.v1.AdvisoryService", "GetModel", "unary"),
      reloadModel(*this, "annulus.v1.AdvisoryService", "ReloadModel", "unary"),
      torqueDrag(*this, "annulus.v1.AdvisoryService", "TorqueDrag", "unary"),
      submitRecomputation(*this, "annulus.v1.RecomputationService", "SubmitRecomputation", "unary"),
      getRecomputation(*this, "annulus.v1.RecomputationService", "GetRecomputation", "unary"),
      listRecomputations(*this, "annulus.v1.RecomputationService", "ListRecomputations", "unary"),
      cancelRecomputation(*this, "annulus.v1.RecomputationService", "CancelRecomputation", "unary"),
      watchRecomputation(*this, "annulus.v1.RecomputationService", "WatchRecomputation",
                         "server_stream") {
  for (MethodMetrics* m :
       {&predict, &recommend, &streamAdvisories, &estimateFriction, &listModels, &getModel,
        &reloadModel, &torqueDrag, &submitRecomputation, &getRecomputation, &listRecomputations,
        &cancelRecomputation, &watchRecomputation})
    byPath_[m->path()] = m;
  predictDuration_ = &predictDuration.Add({}, latencyBuckets_s());
  predictions_ = &predictions.Add({});
  outOfEnvelope_ = &outOfEnvelope.Add({});
  riskLow_ = &resonanceRisk.Add({{"level", "low"}});
  riskModerate_ = &resonanceRisk.Add({{"level", "moderate"}});
  riskHigh_ = &resonanceRisk.Add({{"level", "high"}});
  // The recomputation service sets annulus_recomputations{state} (lowercase job states) at once.
  reloadOk_ = &modelReloads.Add({{"result", "ok"}});
  reloadFailed_ = &modelReloads.Add({{"result", "rejected"}});
  telemetryFrames.Add({{"source", "grpc"}});
}

void Metrics::recordPrediction(const Prediction& p, double seconds) {
  predictDuration_->Observe(seconds);
  predictions_->Increment();
  if (!p.inEnvelope) outOfEnvelope_->Increment();
  switch (p.risk.level) {
    case RiskLevel::Low:
      riskLow_->Increment();
      break;
    case RiskLevel::Moderate:
      riskModerate_->Increment();
      break;
    case RiskLevel::High:
      riskHigh_->Increment();
      break;
  }
}

void Metrics::setActiveModel(const std::string& name, const std::string& version) {
  std::lock_guard lock(modelMutex_);
  // One series: the old model's is removed so dashboards show the active one only.
  if (modelInfo_ != nullptr) modelInfo.Remove(modelInfo_);
  modelInfo_ = &modelInfo.Add({{"model", name}, {"version", version}});
  modelInfo_->Set(1);
}

MethodMetrics* Metrics::method(const std::string& path) {
  const auto it = byPath_.find(path);
  return it == byPath_.end() ? nullptr : it->second;
}

void Metrics::recordReload(bool ok) { (ok ? reloadOk_ : reloadFailed_)->Increment(); }

// ---- dashboard history ----

DashboardHistory::DashboardHistory(std::shared_ptr<prometheus::Registry> registry,
                                   std::size_t capacity)
    : registry_(std::move(registry)), capacity_(capacity) {}

namespace {
std::string label(const prometheus::ClientMetric& m, const std::string& name) {
  for (const auto& l : m.label)
    if (l.name == name) return l.value;
  return {};
}

// Quantile from the difference of two cumulative bucket vectors (linear inside a bucket, as
// Prometheus' histogram_quantile does).
double quantileMs(const std::vector<double>& now, const std::vector<double>& before, double q) {
  const auto& bounds = Metrics::latencyBuckets_s();
  if (now.size() != bounds.size() + 1 || before.size() != now.size()) return 0.0;
  const double total = now.back() - before.back();
  if (total <= 0) return 0.0;
  const double rank = q * total;
  double prevCount = 0.0, prevBound = 0.0;
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    const double c = now[i] - before[i];
    if (c >= rank) {
      const double inBucket = c - prevCount;
      const double frac = inBucket > 0 ? (rank - prevCount) / inBucket : 1.0;
      return 1e3 * (prevBound + frac * (bounds[i] - prevBound));
    }
    prevCount = c;
    prevBound = bounds[i];
  }
  return 1e3 * bounds.back();
}
}  // namespace

DashboardHistory::Totals DashboardHistory::collect() const {
  Totals t;
  t.time_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  t.latencyBucketCounts.assign(Metrics::latencyBuckets_s().size() + 1, 0.0);
  for (const prometheus::MetricFamily& f : registry_->Collect()) {
    for (const prometheus::ClientMetric& m : f.metric) {
      if (f.name == "grpc_server_handled_total") {
        t.requests += m.counter.value;
        if (label(m, "grpc_code") != "OK") t.errors += m.counter.value;
      } else if (f.name == "grpc_server_handling_seconds" && label(m, "grpc_type") == "unary" &&
                 m.histogram.bucket.size() == t.latencyBucketCounts.size()) {
        // Unary calls only: a telemetry stream's "latency" is its lifetime.
        for (std::size_t i = 0; i < m.histogram.bucket.size(); ++i)
          t.latencyBucketCounts[i] += static_cast<double>(m.histogram.bucket[i].cumulative_count);
      } else if (f.name == "annulus_predictions_total") {
        t.predictions += m.counter.value;
      } else if (f.name == "annulus_out_of_envelope_total") {
        t.outOfEnvelope += m.counter.value;
      } else if (f.name == "annulus_resonance_risk_total") {
        const std::string level = label(m, "level");
        (level == "high"       ? t.riskHigh
         : level == "moderate" ? t.riskModerate
                               : t.riskLow) += m.counter.value;
      } else if (f.name == "annulus_recomputations") {
        const std::string state = label(m, "state");
        if (state == "queued") t.recompQueued = m.gauge.value;
        if (state == "running") t.recompRunning = m.gauge.value;
      } else if (f.name == "annulus_channel_issues_total") {
        t.channelIssues += m.counter.value;
      } else if (f.name == "annulus_stream_torque_newton_metres") {
        const std::string q = label(m, "quantity");
        (q == "measured"    ? t.measuredTorque_Nm
         : q == "predicted" ? t.predictedTorque_Nm
                            : t.predictedTorqueSd_Nm) = m.gauge.value;
      } else if (f.name == "annulus_stream_friction_coefficient") {
        (label(m, "quantity") == "trend" ? t.frictionTrend : t.frictionEstimate) = m.gauge.value;
      } else if (f.name == "annulus_rig_state" && m.gauge.value > 0) {
        t.rigStates += (t.rigStates.empty() ? "" : ", ") + label(m, "state") + " x" +
                       std::to_string(static_cast<long>(m.gauge.value));
      } else if (f.name == "annulus_model_info" && m.gauge.value > 0) {
        t.model = label(m, "model");
        t.version = label(m, "version");
      }
    }
  }
  return t;
}

void DashboardHistory::sample() {
  Totals now = collect();
  std::lock_guard lock(mutex_);
  model_ = now.model;
  version_ = now.version;
  if (haveLast_) {
    const double dt = std::max(1e-3, now.time_s - last_.time_s);
    auto rate = [dt](double a, double b) { return std::max(0.0, a - b) / dt; };
    Sample s{};
    s.time_s = now.time_s;
    s.requests_per_s = rate(now.requests, last_.requests);
    s.errors_per_s = rate(now.errors, last_.errors);
    s.p50_ms = quantileMs(now.latencyBucketCounts, last_.latencyBucketCounts, 0.50);
    s.p99_ms = quantileMs(now.latencyBucketCounts, last_.latencyBucketCounts, 0.99);
    s.predictions_per_s = rate(now.predictions, last_.predictions);
    s.outOfEnvelope_per_s = rate(now.outOfEnvelope, last_.outOfEnvelope);
    s.low_per_s = rate(now.riskLow, last_.riskLow);
    s.moderate_per_s = rate(now.riskModerate, last_.riskModerate);
    s.high_per_s = rate(now.riskHigh, last_.riskHigh);
    s.recompQueued = now.recompQueued;
    s.recompRunning = now.recompRunning;
    s.channelIssues_per_s = rate(now.channelIssues, last_.channelIssues);
    s.measuredTorque_Nm = now.measuredTorque_Nm;
    s.predictedTorque_Nm = now.predictedTorque_Nm;
    s.predictedTorqueSd_Nm = now.predictedTorqueSd_Nm;
    s.frictionEstimate = now.frictionEstimate;
    s.frictionTrend = now.frictionTrend;
    samples_.push_back(s);
    while (samples_.size() > capacity_) samples_.pop_front();
  }
  last_ = std::move(now);
  haveLast_ = true;
}

std::string DashboardHistory::json() const {
  std::lock_guard lock(mutex_);
  nlohmann::json j;
  j["model"] = model_;
  j["version"] = version_;
  j["totals"] = {{"requests", last_.requests},       {"errors", last_.errors},
                 {"predictions", last_.predictions}, {"out_of_envelope", last_.outOfEnvelope},
                 {"risk_low", last_.riskLow},        {"risk_moderate", last_.riskModerate},
                 {"risk_high", last_.riskHigh},      {"channel_issues", last_.channelIssues}};
  j["rig_states"] = last_.rigStates;
  auto& cols = j["series"];
  for (const char* k :
       {"t", "requests_per_s", "errors_per_s", "p50_ms", "p99_ms", "predictions_per_s",
        "out_of_envelope_per_s", "low_per_s", "moderate_per_s", "high_per_s",
        "recomputations_queued", "recomputations_running", "channel_issues_per_s",
        "stream_measured_torque_Nm", "stream_predicted_torque_Nm", "stream_predicted_torque_sd_Nm",
        "friction_estimate", "friction_trend"})
    cols[k] = nlohmann::json::array();
  for (const Sample& s : samples_) {
    cols["t"].push_back(s.time_s);
    cols["requests_per_s"].push_back(s.requests_per_s);
    cols["errors_per_s"].push_back(s.errors_per_s);
    cols["p50_ms"].push_back(s.p50_ms);
    cols["p99_ms"].push_back(s.p99_ms);
    cols["predictions_per_s"].push_back(s.predictions_per_s);
    cols["out_of_envelope_per_s"].push_back(s.outOfEnvelope_per_s);
    cols["low_per_s"].push_back(s.low_per_s);
    cols["moderate_per_s"].push_back(s.moderate_per_s);
    cols["high_per_s"].push_back(s.high_per_s);
    cols["recomputations_queued"].push_back(s.recompQueued);
    cols["recomputations_running"].push_back(s.recompRunning);
    cols["channel_issues_per_s"].push_back(s.channelIssues_per_s);
    cols["stream_measured_torque_Nm"].push_back(s.measuredTorque_Nm);
    cols["stream_predicted_torque_Nm"].push_back(s.predictedTorque_Nm);
    cols["stream_predicted_torque_sd_Nm"].push_back(s.predictedTorqueSd_Nm);
    cols["friction_estimate"].push_back(s.frictionEstimate);
    cols["friction_trend"].push_back(s.frictionTrend);
  }
  return j.dump();
}

}  // namespace annulus::server
