#pragma once
// Friction back-calculation gate: an estimate from measured torque is meaningful only while the
// string rotates steadily (docs/physics.md sec. 11), on or off bottom with the matching torque
// model (bit torque on bottom, none off bottom). Collects frames into a window and says, for every
// frame, either "estimate now from these means" or why not.
#include <optional>
#include <string>
#include <vector>

#include "annulus/telemetry/config.hpp"
#include "annulus/telemetry/rig_state.hpp"

namespace annulus::telemetry {

struct WindowSample {
  RigState state = RigState::Unknown;
  std::optional<double> rotarySpeed_rpm;  // the rotary speed used for this frame
  std::optional<double> torque_Nm;        // fresh TQA this frame
  double feedForce_N = 0.0;
};

struct WindowVerdict {
  bool estimate = false;  // the window is full and steady: estimate from the means
  double meanRotarySpeed_rpm = 0.0;
  double meanTorque_Nm = 0.0;
  double meanFeedForce_N = 0.0;
  bool onBottom = false;      // the bit-torque term applies
  std::string skippedReason;  // when !estimate
};

class FrictionWindow {
 public:
  explicit FrictionWindow(FrictionWindowConfig c) : c_(c) {}
  WindowVerdict add(const WindowSample& s);

 private:
  FrictionWindowConfig c_;
  std::vector<WindowSample> window_;
};

}  // namespace annulus::telemetry
