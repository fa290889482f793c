#include "annulus/telemetry/friction_window.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "annulus/core/error.hpp"

namespace annulus::telemetry {

namespace {

// (max - min) / mean of one quantity over the window; 0 for a zero mean.
double spread(const std::vector<WindowSample>& w, double (*get)(const WindowSample&)) {
  double lo = get(w.front()), hi = lo, sum = 0.0;
  for (const auto& s : w) {
    lo = std::min(lo, get(s));
    hi = std::max(hi, get(s));
    sum += get(s);
  }
  const double mean = sum / static_cast<double>(w.size());
  return mean > 0 ? (hi - lo) / mean : 0.0;
}

// Mean and sample standard deviation.
std::pair<double, double> meanStd(const std::vector<WindowSample>& w,
                                  double (*get)(const WindowSample&)) {
  double sum = 0.0, sq = 0.0;
  for (const auto& s : w) sum += get(s);
  const double n = static_cast<double>(w.size()), mean = sum / n;
  for (const auto& s : w) sq += (get(s) - mean) * (get(s) - mean);
  return {mean, w.size() > 1 ? std::sqrt(sq / (n - 1.0)) : 0.0};
}

double rpmOf(const WindowSample& s) { return *s.rotarySpeed_rpm; }
double torqueOf(const WindowSample& s) { return *s.torque_Nm; }
double hookloadOf(const WindowSample& s) { return *s.hookload_N; }

std::string percent(double x) { return formatNumber(std::round(1000.0 * x) / 10.0) + " %"; }

}  // namespace

WindowVerdict FrictionWindow::add(const WindowSample& s) {
  WindowVerdict v;
  const bool rotatingState =
      s.state == RigState::RotaryDrilling || s.state == RigState::RotatingOffBottom;
  const bool trippingState =
      withWell_ && (s.state == RigState::TrippingIn || s.state == RigState::TrippingOut);
  if (!rotatingState && !trippingState) {
    window_.clear();
    v.skippedReason = std::string("rig state ") + toString(s.state) +
                      (withWell_ ? ": friction is back-calculated only while rotating steadily "
                                   "(ROTARY_DRILLING, ROTATING_OFF_BOTTOM) or tripping "
                                   "(TRIPPING_OUT, TRIPPING_IN)"
                                 : ": friction is back-calculated only while rotating steadily "
                                   "(ROTARY_DRILLING, ROTATING_OFF_BOTTOM)");
    return v;
  }
  if (rotatingState && (!s.torque_Nm || !s.rotarySpeed_rpm)) {
    window_.clear();
    v.skippedReason =
        !s.torque_Nm ? "no good torque (TQA) in this frame" : "no rotary speed for this frame";
    return v;
  }
  if (trippingState && !s.hookload_N) {
    window_.clear();
    v.skippedReason = "no good hookload (HKLA) in this frame";
    return v;
  }
  if (!window_.empty() && window_.back().state != s.state) window_.clear();
  window_.push_back(s);
  const auto n = static_cast<std::size_t>(std::max(1, c_.frames));
  if (window_.size() < n) {
    v.skippedReason = "steady window filling: " + std::to_string(window_.size()) + " of " +
                      std::to_string(n) + " frames";
    return v;
  }
  if (rotatingState) {
    const double dRpm = spread(window_, rpmOf), dTorque = spread(window_, torqueOf);
    if (dRpm > c_.maxRpmVariation || dTorque > c_.maxTorqueVariation) {
      v.skippedReason = "window not steady: rotary speed varies " + percent(dRpm) + " (limit " +
                        percent(c_.maxRpmVariation) + "), torque " + percent(dTorque) + " (limit " +
                        percent(c_.maxTorqueVariation) + ")";
      window_.erase(window_.begin());
      return v;
    }
  } else if (const double dHook = spread(window_, hookloadOf); dHook > c_.maxTorqueVariation) {
    v.skippedReason = "window not steady: hookload varies " + percent(dHook) + " (limit " +
                      percent(c_.maxTorqueVariation) + ")";
    window_.erase(window_.begin());
    return v;
  }
  v.estimate = true;
  v.state = s.state;
  v.onBottom = s.state == RigState::RotaryDrilling;
  double depthSum = 0.0;
  int depths = 0;
  for (const auto& w : window_) {
    if (rotatingState) {
      v.meanRotarySpeed_rpm += *w.rotarySpeed_rpm / static_cast<double>(n);
      v.meanTorque_Nm += *w.torque_Nm / static_cast<double>(n);
    }
    v.meanFeedForce_N += w.feedForce_N / static_cast<double>(n);
    if (w.bitDepth_m) depthSum += *w.bitDepth_m, ++depths;
  }
  if (rotatingState) v.torqueStd_Nm = meanStd(window_, torqueOf).second;
  if (trippingState) std::tie(v.meanHookload_N, v.hookloadStd_N) = meanStd(window_, hookloadOf);
  if (depths > 0) v.meanBitDepth_m = depthSum / depths;
  window_.clear();
  return v;
}

}  // namespace annulus::telemetry
