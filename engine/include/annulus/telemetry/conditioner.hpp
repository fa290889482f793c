#pragma once
// Channel conditioning (docs/rig-data.md "Conditioning rules"): per channel and frame, vendor
// alias -> canonical mnemonic, null sentinels, unit conversion to SI (mass units on force
// channels read as weight), plausibility ranges, duplicates, and hold-last-good with a time limit.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "annulus/telemetry/config.hpp"
#include "annulus/telemetry/frame.hpp"

namespace annulus::telemetry {

// Canonical channels, indexed as in annulus::units::channels().
inline constexpr std::size_t kMaxChannels = 16;
std::size_t channelCount();
std::optional<std::size_t> channelIndex(const std::string& canonicalMnemonic);
const char* channelMnemonic(std::size_t index);

struct ConditionedFrame {
  std::optional<std::int64_t> time_unix_ms;
  std::array<std::optional<double>, kMaxChannels> value_SI{};  // fresh or held; nothing: unknown
  std::array<bool, kMaxChannels> fresh{};                      // accepted from this frame
  std::vector<ChannelIssue> issues;                            // at most the configured cap
  std::size_t issuesOmitted = 0;                               // beyond the cap
};

class Conditioner {
 public:
  explicit Conditioner(ConditioningConfig config, std::size_t maxIssues = 20);
  ConditionedFrame condition(const Frame& frame);

 private:
  struct Good {
    double value_SI = 0.0;
    std::optional<std::int64_t> time_unix_ms;
    std::uint64_t frame = 0;
    bool staleReported = false;
  };
  std::optional<std::size_t> resolve(const std::string& mnemonic) const;
  bool isNullSentinel(double v) const;
  void report(ConditionedFrame& out, ChannelIssue issue) const;
  void accept(const RawChannel& c, std::size_t idx, ConditionedFrame& out);
  bool withinHold(const Good& g, const std::optional<std::int64_t>& now) const;
  void fillHeld(ConditionedFrame& out);

  ConditioningConfig config_;
  std::size_t maxIssues_;
  std::array<std::optional<PlausibleRange>, kMaxChannels> ranges_{};
  std::unordered_map<std::string, std::size_t> aliasIndex_;
  std::array<std::optional<Good>, kMaxChannels> lastGood_{};
  std::unordered_set<std::string> unknownSeen_;  // reported once per stream, bounded
  std::uint64_t frameCount_ = 0;
};

}  // namespace annulus::telemetry
