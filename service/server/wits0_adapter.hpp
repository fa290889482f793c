#pragma once
// The WITS0 adapter (CONTRACTS.md "WITS0 adapter"): a TCP client to the rig EDR's WITS port
// (reconnecting with backoff) or a listener accepting one EDR at a time. Bytes in are decoded
// by the engine codec, each packet goes through the engine telemetry pipeline (the same one as
// StreamAdvisories), and one advice packet per advisory goes back. This file only moves bytes.
#include <yaml-cpp/yaml.h>

#include <atomic>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <thread>

#include "annulus/core/error.hpp"
#include "annulus/telemetry/wits0.hpp"
#include "server/model_store.hpp"

namespace annulus::server {

class Metrics;

struct Wits0Config {
  bool enabled = false;
  std::string mode = "client";  // client | listen
  std::string address = "127.0.0.1:5000";
  std::string map = "default";  // default | a YAML file {"0118": TQA, ...}
  telemetry::Wits0Units units = telemetry::Wits0Units::Metric;
  bool sendAfterReceive = false;  // send an (empty) packet on connect: some EDRs wait for one
  std::map<int, telemetry::AdviceField> advice = {
      {141, telemetry::AdviceField::PredictedTorque},
      {142, telemetry::AdviceField::PredictedTorqueSigma},
      {143, telemetry::AdviceField::FrictionEstimate},
      {144, telemetry::AdviceField::ResonanceRiskLevel},
      {145, telemetry::AdviceField::RecommendedRpm}};
  double reconnectMin_s = 0.2;   // backoff doubles from here ...
  double reconnectMax_s = 10.0;  // ... up to here
};

// The `wits0:` section of the server config; every bad key is recorded under "wits0.<key>".
Wits0Config parseWits0Config(const YAML::Node& node, ProblemList& problems);

class Wits0Adapter {
 public:
  Wits0Adapter(Wits0Config config, ModelStore& store, Metrics& metrics);
  ~Wits0Adapter();  // stops and joins
  Wits0Adapter(const Wits0Adapter&) = delete;
  Wits0Adapter& operator=(const Wits0Adapter&) = delete;

  bool connected() const { return connected_.load(); }
  std::uint64_t reconnects() const { return reconnects_.load(); }
  std::uint64_t packets() const { return packets_.load(); }
  int listenPort() const { return listenPort_.load(); }  // listen mode, once bound

 private:
  void run();
  void serve(int fd);  // one connection until it closes or the adapter stops
  int connectOnce();   // client mode: a connected socket or -1

  Wits0Config config_;
  ModelStore& store_;
  Metrics& metrics_;
  telemetry::Wits0Map map_;
  std::optional<telemetry::Pipeline> pipeline_;  // one stream across reconnects
  std::atomic<bool> stop_{false}, connected_{false};
  std::atomic<std::uint64_t> reconnects_{0}, packets_{0};
  std::atomic<int> listenPort_{0};
  int listenFd_ = -1;
  std::thread thread_;
};

}  // namespace annulus::server
