#pragma once
// The proto edge of the telemetry path: v1 messages <-> the engine pipeline's types
// (annulus/telemetry/pipeline.hpp). No conditioning here; the engine does it for every source.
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
StreamSetup streamSetupFromProto(const v1::StreamConfig& config, ProblemList& problems);

void toProto(const telemetry::Advisory& advisory, v1::Advisory* out);

}  // namespace annulus::server
