#pragma once
// Validation at the edge: proto messages -> engine value types, every bad field named; and the
// mapping of InputError to INVALID_ARGUMENT with google.rpc.BadRequest details.
#include <grpcpp/support/status.h>

#include <string>

#include "annulus/advisory/types.hpp"
#include "annulus/core/error.hpp"
#include "annulus/v1/advisory.pb.h"
#include "server/bad_request.hpp"

namespace annulus::server {

// Converts `point` (unset fields take their documented defaults) and records every problem
// under `prefix` (e.g. "point.") in `problems`. rotary_speed_rpm is required.
OperatingPoint toOperatingPoint(const v1::OperatingPoint& point, const std::string& prefix,
                                ProblemList& problems, bool requireRpm = true);
// Checks an engine OperatingPoint against the same physical ranges (telemetry path).
void checkOperatingPoint(const OperatingPoint& point, const std::string& prefix,
                         ProblemList& problems);

void toProto(const OperatingPoint& point, v1::OperatingPoint* out);
void toProto(const Prediction& prediction, v1::Prediction* out);
void toProto(const ModelInfo& info, v1::ModelInfo* out);

// INVALID_ARGUMENT whose message lists the problems and whose details carry a
// google.rpc.BadRequest, both bounded (server/bad_request.hpp).
grpc::Status invalidArgument(const InputError& error);

}  // namespace annulus::server
