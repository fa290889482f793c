#pragma once
// `annulus replay --server ADDR`: the log's frames over a server's StreamAdvisories, one
// advisory back per frame, mapped to the same output records as the in-process path.
#include <memory>
#include <string>

#include "annulus/advisory/types.hpp"
#include "annulus/telemetry/frame.hpp"
#include "cli/replay_output.hpp"

namespace annulus::cli {

class RemoteStream {
 public:
  virtual ~RemoteStream() = default;
  virtual void answer(const telemetry::Frame& frame, ReplayRecord& record) = 0;
  virtual void finish() = 0;  // throws std::runtime_error when the stream ended with an error
};

// Opens the stream and sends the StreamConfig (base point, telemetry map text, well file text
// (empty: none), block weight, one advisory per frame). InputError("--server") when this build
// has no gRPC client.
std::unique_ptr<RemoteStream> openRemoteStream(const std::string& address,
                                               const OperatingPoint& base,
                                               const std::string& mapYaml,
                                               const std::string& wellYaml = "",
                                               double blockWeight_N = 0.0);

}  // namespace annulus::cli
