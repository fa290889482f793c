#pragma once
// A telemetry pipeline answer -> one row of `annulus replay` output.
#include <string>

#include "annulus/telemetry/pipeline.hpp"
#include "cli/replay_output.hpp"

namespace annulus::cli {

std::string describeIssue(const std::string& mnemonic, const std::string& reason,
                          const std::optional<double>& value, const std::string& unit,
                          const std::string& detail);
void fillRecord(const telemetry::Advisory& a, ReplayRecord& r);

}  // namespace annulus::cli
