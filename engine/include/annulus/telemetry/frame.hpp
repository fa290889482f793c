#pragma once
// A telemetry frame as every source delivers it (gRPC stream, replayed WITSML log, WITS0), before
// conditioning, and the structured issues conditioning reports (docs/interfaces.md "Telemetry").
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace annulus::telemetry {

struct RawChannel {
  std::string mnemonic;         // as the source names it (a vendor alias is allowed)
  std::optional<double> value;  // nothing: an empty sample
  std::string unit;             // Energistics unit symbol as sent
  bool sourceNull = false;      // the source marked it null (e.g. a WITSML curve's nullValue)
};

struct Frame {
  std::optional<std::int64_t> time_unix_ms;  // nothing: the source has no time (a depth log)
  std::vector<RawChannel> channels;
};

enum class IssueReason { Null, Implausible, UnknownUnit, Stale, Duplicate, UnknownMnemonic };
// "null", "implausible", "unknown_unit", "stale", "duplicate", "unknown_mnemonic"
const char* toString(IssueReason r);
inline constexpr int kIssueReasonCount = 6;

struct ChannelIssue {
  std::string mnemonic;         // as sent
  std::optional<double> value;  // the raw value; nothing for an empty or non-finite sample
  std::string unit;             // as sent
  IssueReason reason = IssueReason::Null;
  std::string detail;  // what was wrong and what was used instead
};

}  // namespace annulus::telemetry
