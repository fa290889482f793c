#include "annulus/telemetry/friction_window.hpp"

#include <algorithm>
#include <cmath>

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

double rpmOf(const WindowSample& s) { return *s.rotarySpeed_rpm; }
double torqueOf(const WindowSample& s) { return *s.torque_Nm; }

std::string percent(double x) { return formatNumber(std::round(1000.0 * x) / 10.0) + " %"; }

}  // namespace

WindowVerdict FrictionWindow::add(const WindowSample& s) {
  WindowVerdict v;
  const bool rotatingState =
      s.state == RigState::RotaryDrilling || s.state == RigState::RotatingOffBottom;
  if (!rotatingState) {
    window_.clear();
    v.skippedReason = std::string("rig state ") + toString(s.state) +
                      ": friction is back-calculated only while rotating steadily "
                      "(ROTARY_DRILLING, ROTATING_OFF_BOTTOM)";
    return v;
  }
  if (!s.torque_Nm || !s.rotarySpeed_rpm) {
    window_.clear();
    v.skippedReason =
        !s.torque_Nm ? "no good torque (TQA) in this frame" : "no rotary speed for this frame";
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
  const double dRpm = spread(window_, rpmOf), dTorque = spread(window_, torqueOf);
  if (dRpm > c_.maxRpmVariation || dTorque > c_.maxTorqueVariation) {
    v.skippedReason = "window not steady: rotary speed varies " + percent(dRpm) + " (limit " +
                      percent(c_.maxRpmVariation) + "), torque " + percent(dTorque) + " (limit " +
                      percent(c_.maxTorqueVariation) + ")";
    window_.erase(window_.begin());
    return v;
  }
  v.estimate = true;
  v.onBottom = s.state == RigState::RotaryDrilling;
  for (const auto& w : window_) {
    v.meanRotarySpeed_rpm += *w.rotarySpeed_rpm / static_cast<double>(n);
    v.meanTorque_Nm += *w.torque_Nm / static_cast<double>(n);
    v.meanFeedForce_N += w.feedForce_N / static_cast<double>(n);
  }
  window_.clear();
  return v;
}

}  // namespace annulus::telemetry
