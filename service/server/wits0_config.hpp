#pragma once
// The `wits0:` section of the server config (docs/interfaces.md "WITS0 adapter").
#include <map>
#include <string>

#include "annulus/core/error.hpp"
#include "annulus/telemetry/wits0.hpp"

namespace YAML {
class Node;
}

namespace annulus::server {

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

}  // namespace annulus::server
