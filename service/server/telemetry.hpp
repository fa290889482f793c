#pragma once
// The proto edge of the telemetry path: v1 messages <-> the engine pipeline's types
// (annulus/telemetry/pipeline.hpp). No conditioning here; the engine does it for every source.
#include <memory>
#include <string>

#include "annulus/core/error.hpp"
#include "annulus/telemetry/pipeline.hpp"
#include "annulus/v1/advisory.pb.h"

namespace annulus::server {

telemetry::Frame fromProto(const v1::TelemetryFrame& frame);

// The stream's settings and telemetry map from its StreamConfig; every bad field is recorded in
// `problems` under "config." (a malformed StreamConfig is the one thing that ends a stream).
struct StreamSetup {
  telemetry::TelemetryConfig telemetry;
  telemetry::StreamSettings settings;
};
// `serverWell`: the server's `well:` (may be null), used when config.well_yaml is empty; a bad
// well_yaml is recorded as config.well_yaml.<key path>.
StreamSetup streamSetupFromProto(const v1::StreamConfig& config, ProblemList& problems,
                                 std::shared_ptr<const well::Well> serverWell = nullptr);

void toProto(const telemetry::Advisory& advisory, v1::Advisory* out);

}  // namespace annulus::server
