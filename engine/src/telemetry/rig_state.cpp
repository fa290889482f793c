#include "annulus/telemetry/rig_state.hpp"

#include <cmath>

#include "annulus/units/units.hpp"

namespace annulus::telemetry {

namespace {

struct Idx {
  std::size_t dbtm, dmea, bpos, hkla, rpma, mfia, woba;
};

const Idx& idx() {
  static const Idx i{*channelIndex("DBTM"), *channelIndex("DMEA"), *channelIndex("BPOS"),
                     *channelIndex("HKLA"), *channelIndex("RPMA"), *channelIndex("MFIA"),
                     *channelIndex("WOBA")};
  return i;
}

// d(position)/dt between this fresh sample and the previous one; updates the previous sample.
std::optional<double> rate(const ConditionedFrame& f, std::size_t i, std::optional<double>& prev,
                           std::optional<std::int64_t>& prevTime) {
  if (!f.fresh[i] || !f.time_unix_ms) return std::nullopt;
  std::optional<double> r;
  if (prev && prevTime && *prevTime != *f.time_unix_ms)
    r = (*f.value_SI[i] - *prev) / (1e-3 * static_cast<double>(*f.time_unix_ms - *prevTime));
  prev = f.value_SI[i];
  prevTime = f.time_unix_ms;
  return r;
}

}  // namespace

const char* toString(RigState s) {
  switch (s) {
    case RigState::Unknown:
      return "UNKNOWN";
    case RigState::RotaryDrilling:
      return "ROTARY_DRILLING";
    case RigState::Sliding:
      return "SLIDING";
    case RigState::RotatingOffBottom:
      return "ROTATING_OFF_BOTTOM";
    case RigState::TrippingIn:
      return "TRIPPING_IN";
    case RigState::TrippingOut:
      return "TRIPPING_OUT";
    case RigState::InSlips:
      return "IN_SLIPS";
    case RigState::Circulating:
      return "CIRCULATING";
    case RigState::Idle:
      return "IDLE";
  }
  return "UNKNOWN";
}

// Bit speed along the hole: from bit depth when it is sent, else from the block (the block
// moving down runs the bit in).
std::optional<double> RigStateDetector::movingSpeed(const ConditionedFrame& f) {
  const Idx& i = idx();
  const auto bit = rate(f, i.dbtm, prevBitDepth_m_, prevBitTime_ms_);
  const auto block = rate(f, i.bpos, prevBlock_m_, prevBlockTime_ms_);
  if (bit) return bit;
  if (block) return -*block;
  return std::nullopt;
}

RigState RigStateDetector::update(const ConditionedFrame& f) {
  const Idx& i = idx();
  speed_m_s_ = movingSpeed(f);
  const auto& v = f.value_SI;
  const bool anything = v[i.rpma] || v[i.hkla] || v[i.woba] || v[i.dbtm] || v[i.mfia];
  if (!anything) return RigState::Unknown;
  if (v[i.hkla] && *v[i.hkla] < t_.inSlipsHookload_N) return RigState::InSlips;
  const bool wobOn = v[i.woba] && *v[i.woba] > t_.onBottomWob_N;
  const bool depthsOn =
      !(v[i.dbtm] && v[i.dmea]) || *v[i.dmea] - *v[i.dbtm] <= t_.onBottomTolerance_m;
  const bool rotating =
      v[i.rpma] && units::fromSI(*v[i.rpma], "rpm", units::Quantity::RotarySpeed) > t_.rotating_rpm;
  const bool circulating =
      v[i.mfia] &&
      units::fromSI(*v[i.mfia], "L/min", units::Quantity::FlowRate) > t_.circulatingFlow_L_min;
  if (wobOn && depthsOn) return rotating ? RigState::RotaryDrilling : RigState::Sliding;
  if (speed_m_s_ && std::abs(*speed_m_s_) > t_.trippingSpeed_m_s)
    return *speed_m_s_ > 0 ? RigState::TrippingIn : RigState::TrippingOut;
  if (rotating) return RigState::RotatingOffBottom;
  if (circulating) return RigState::Circulating;
  return RigState::Idle;
}

}  // namespace annulus::telemetry
