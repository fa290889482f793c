#pragma once
// Rig state from the conditioned channels (docs/physics.md sec. 11 "Rig data"; thresholds as data
// in RigStateThresholds): on bottom when hole depth - bit depth is within a tolerance and WOB is
// above a threshold; tripping from bit (or block) motion off bottom; in slips when the hookload
// falls to the block weight.
#include <cstdint>
#include <optional>

#include "annulus/telemetry/conditioner.hpp"
#include "annulus/telemetry/config.hpp"

namespace annulus::telemetry {

enum class RigState {
  Unknown,
  RotaryDrilling,
  Sliding,
  RotatingOffBottom,
  TrippingIn,
  TrippingOut,
  InSlips,
  Circulating,
  Idle,
};
inline constexpr int kRigStateCount = 9;
// "ROTARY_DRILLING", "SLIDING", ... as in docs/interfaces.md "Telemetry".
const char* toString(RigState s);

class RigStateDetector {
 public:
  explicit RigStateDetector(RigStateThresholds t) : t_(t) {}
  RigState update(const ConditionedFrame& f);
  // Bit speed along the hole of the last update, m/s (positive: going in); nothing when unknown.
  std::optional<double> bitSpeed_m_s() const { return speed_m_s_; }

 private:
  std::optional<double> movingSpeed(const ConditionedFrame& f);
  RigStateThresholds t_;
  std::optional<double> prevBitDepth_m_, prevBlock_m_;
  std::optional<std::int64_t> prevBitTime_ms_, prevBlockTime_ms_;
  std::optional<double> speed_m_s_;
};

}  // namespace annulus::telemetry
