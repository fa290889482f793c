#pragma once
// Error details of bounded size. A request with many bad fields (200,000 unknown setpoints in
// one Recommend, 50,000 unknown mnemonics in one frame) must not make a status of tens of
// megabytes: the trailers would exceed a client's metadata limit (8 KiB by default), which turns
// the answer into RESOURCE_EXHAUSTED, and the server would hold them in memory meanwhile.
#include <grpcpp/support/status.h>

#include <cstddef>
#include <string>
#include <vector>

#include "annulus/core/error.hpp"

namespace annulus::server {

// The trailers carry the message twice (grpc-message, and inside grpc-status-details-bin, which
// is base64: 4/3 larger); these bounds keep them under 8 KiB together.
struct ViolationLimits {
  std::size_t maxViolations = 20;   // then one more entry: "and K more"
  std::size_t maxFieldChars = 100;  // a field path echoes request keys: shortened
  std::size_t maxDescriptionChars = 160;
  std::size_t maxViolationBytes = 3000;  // fields and descriptions together
  std::size_t maxMessageChars = 1024;    // the status message
};

// `text` cut to `maxChars` bytes (on a UTF-8 boundary) with "..." appended when it was longer;
// control characters become '?', so that a client's bytes never reach a log line raw.
std::string shorten(const std::string& text, std::size_t maxChars);

// At most limits.maxViolations problems (and maxViolationBytes), each shortened; when more were
// given, a last entry "(and K more)" says how many were left out.
std::vector<InputProblem> capViolations(const std::vector<InputProblem>& problems,
                                        const ViolationLimits& limits = {});

// A status whose message lists the (capped) problems after `summary` and whose details carry a
// google.rpc.BadRequest with one field violation per kept problem. A few KiB at most.
grpc::Status statusWithViolations(grpc::StatusCode code, const std::string& summary,
                                  const std::vector<InputProblem>& problems,
                                  const ViolationLimits& limits = {});

}  // namespace annulus::server
