#pragma once
// Prometheus metrics of the service (names in docs/interfaces.md): the gRPC-ecosystem grpc_server_*
// family and the annulus_* family. Every label value comes from a fixed set (method names,
// status codes, risk levels, job states, the active model), so series stay bounded.
#include <grpcpp/support/status.h>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <atomic>
#include <chrono>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "annulus/advisory/types.hpp"
#include "server/telemetry_metrics.hpp"
#include "server/well_board.hpp"

namespace annulus::server {

class Metrics;

// One RPC method's series. Handled counters per status code are created on first use.
class MethodMetrics {
 public:
  MethodMetrics(Metrics& metrics, std::string service, std::string method, std::string type);
  void started();
  void handled(grpc::StatusCode code, double seconds);
  std::string path() const { return "/" + service_ + "/" + method_; }

 private:
  Metrics& metrics_;
  std::string service_, method_, type_;
  prometheus::Counter* started_;
  prometheus::Counter* handledOk_;
  prometheus::Histogram* handling_;
};

// Times one RPC from construction to finish(); records started on construction.
class RpcTimer {
 public:
  explicit RpcTimer(MethodMetrics& m) : m_(m), start_(std::chrono::steady_clock::now()) {
    m_.started();
  }
  void finish(const grpc::Status& status) {
    const double s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    m_.handled(status.error_code(), s);
  }
  RpcTimer(const RpcTimer&) = delete;
  RpcTimer& operator=(const RpcTimer&) = delete;

 private:
  MethodMetrics& m_;
  std::chrono::steady_clock::time_point start_;
};

class Metrics {
  // Declared first: everything below is built from it, in declaration order.
  std::shared_ptr<prometheus::Registry> registry_;

 public:
  Metrics();
  std::shared_ptr<prometheus::Registry> registry() const { return registry_; }

  void recordPrediction(const Prediction& p, double seconds);
  void setActiveModel(const std::string& name, const std::string& version);
  void recordReload(bool ok);
  // Unary calls started and not yet finished (the drain on shutdown waits for 0; streams are
  // cancelled instead of waited for).
  int inFlight() const { return inFlight_.load(); }
  // A method's series by its full gRPC path ("/annulus.v1.AdvisoryService/Predict"); null when
  // the method is not one of the annulus services'.
  MethodMetrics* method(const std::string& path);

  prometheus::Family<prometheus::Counter>& grpcStarted;
  prometheus::Family<prometheus::Counter>& grpcHandled;
  prometheus::Family<prometheus::Histogram>& grpcHandling;
  prometheus::Family<prometheus::Histogram>& predictDuration;
  prometheus::Family<prometheus::Counter>& predictions;
  prometheus::Family<prometheus::Counter>& outOfEnvelope;
  prometheus::Family<prometheus::Counter>& resonanceRisk;
  prometheus::Family<prometheus::Gauge>& recomputations;
  prometheus::Family<prometheus::Histogram>& recomputationDuration;
  prometheus::Family<prometheus::Gauge>& modelInfo;
  prometheus::Family<prometheus::Counter>& modelReloads;
  prometheus::Family<prometheus::Counter>& telemetryFrames;  // {source}: grpc, wits0
  TelemetryMetrics telemetry{*registry_};
  WellBoard wellBoard;  // the dashboard's broomstick (/api/well)

  // Methods of the services (fixed set).
  MethodMetrics predict, recommend, streamAdvisories, estimateFriction, listModels, getModel,
      reloadModel, torqueDrag;
  MethodMetrics submitRecomputation, getRecomputation, listRecomputations, cancelRecomputation,
      watchRecomputation;

  static const prometheus::Histogram::BucketBoundaries& latencyBuckets_s();

 private:
  prometheus::Histogram* predictDuration_;
  prometheus::Counter* predictions_;
  prometheus::Counter* outOfEnvelope_;
  prometheus::Counter* riskLow_;
  prometheus::Counter* riskModerate_;
  prometheus::Counter* riskHigh_;
  prometheus::Counter* reloadOk_;
  prometheus::Counter* reloadFailed_;
  std::mutex modelMutex_;
  prometheus::Gauge* modelInfo_ = nullptr;
  std::atomic<int> inFlight_{0};
  std::map<std::string, MethodMetrics*> byPath_;
  friend class MethodMetrics;
};

// Samples the registry once a second and keeps the last `capacity` samples for the built-in
// dashboard (/api/dashboard): rates and latency quantiles over each interval.
class DashboardHistory {
 public:
  explicit DashboardHistory(std::shared_ptr<prometheus::Registry> registry,
                            std::size_t capacity = 600);
  void sample();             // take one sample now (the http server's thread calls it)
  std::string json() const;  // the history as JSON

 private:
  struct Totals {
    double time_s = 0;
    double requests = 0, errors = 0;
    std::vector<double> latencyBucketCounts;  // cumulative, summed over methods
    double predictions = 0, outOfEnvelope = 0, riskLow = 0, riskModerate = 0, riskHigh = 0;
    double recompQueued = 0, recompRunning = 0;
    double channelIssues = 0;
    double measuredTorque_Nm = 0, predictedTorque_Nm = 0, predictedTorqueSd_Nm = 0;
    double frictionEstimate = 0, frictionTrend = 0;
    std::string rigStates;  // "STATE xN, ..." of the open streams
    std::string model, version;
  };
  struct Sample {
    double time_s;
    double requests_per_s, errors_per_s, p50_ms, p99_ms;
    double predictions_per_s, outOfEnvelope_per_s, low_per_s, moderate_per_s, high_per_s;
    double recompQueued, recompRunning;
    double channelIssues_per_s;
    double measuredTorque_Nm, predictedTorque_Nm, predictedTorqueSd_Nm;
    double frictionEstimate, frictionTrend;
  };
  Totals collect() const;

  std::shared_ptr<prometheus::Registry> registry_;
  std::size_t capacity_;
  mutable std::mutex mutex_;
  Totals last_;
  bool haveLast_ = false;
  std::deque<Sample> samples_;
  std::string model_, version_;
};

}  // namespace annulus::server
