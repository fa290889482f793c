#pragma once
// The metrics port: Prometheus text at /metrics (prometheus-cpp registry and serializer, served
// by CivetWeb as prometheus-cpp's own exposer does), the built-in dashboard at / and its data at
// /api/dashboard, /api/well and /api/recomputations. Loopback unless told otherwise.
#include <prometheus/registry.h>

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "server/metrics.hpp"

class CivetServer;

namespace annulus::server {

// The dashboard page (HTML + inline JS, no external assets: the rig network may be air-gapped).
const std::string& dashboardHtml();

class MetricsHttpServer {
 public:
  // `address` "host:port" (port 0 picks a free one). Throws std::runtime_error when it cannot bind.
  // `wells`: served at /api/well (the broomstick of the latest stream with a well); may be null.
  MetricsHttpServer(const std::string& address, std::shared_ptr<prometheus::Registry> registry,
                    double samplePeriod_s = 1.0, const WellBoard* wells = nullptr);
  ~MetricsHttpServer();
  MetricsHttpServer(const MetricsHttpServer&) = delete;
  MetricsHttpServer& operator=(const MetricsHttpServer&) = delete;

  int port() const { return port_; }
  DashboardHistory& history() { return history_; }
  // The body of GET /api/recomputations (the running recomputations, for the dashboard); until
  // it is set the answer is an empty list. Call before serving traffic, or with none in flight.
  void setRecomputationSource(std::function<std::string()> source);

  static constexpr int kWorkers = 16;              // connections served at once
  static constexpr int kRequestTimeout_ms = 2000;  // a request must arrive within this

 private:
  class Handler;
  std::string address_;
  std::shared_ptr<prometheus::Registry> registry_;
  DashboardHistory history_;
  std::unique_ptr<Handler> metricsHandler_, pageHandler_, apiHandler_, wellHandler_,
      recomputationsHandler_;
  std::mutex sourceMutex_;
  std::function<std::string()> recomputationSource_;
  std::unique_ptr<CivetServer> civet_;
  int port_ = 0;
  std::mutex stopMutex_;
  std::condition_variable stopCv_;
  bool stopping_ = false;
  std::thread sampler_;
};

}  // namespace annulus::server
