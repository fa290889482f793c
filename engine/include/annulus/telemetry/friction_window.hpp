#pragma once
// Friction back-calculation gate: an estimate from measured torque is meaningful only while the
// string rotates steadily (docs/physics.md sec. 11), on or off bottom with the matching torque
// model (bit torque on bottom, none off bottom); with a well (docs/torque-drag.md sec. 12) also
// from the hookload while tripping out (pick-up) or in (slack-off). Collects frames into a window
// and says, for every frame, either "estimate now from these means" or why not.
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
  std::optional<double> hookload_N;  // fresh HKLA this frame
  std::optional<double> bitDepth_m;  // DBTM used this frame
};

struct WindowVerdict {
  bool estimate = false;  // the window is full and steady: estimate from the means
  double meanRotarySpeed_rpm = 0.0;
  double meanTorque_Nm = 0.0;
  double meanFeedForce_N = 0.0;
  bool onBottom = false;                             // the bit-torque term applies
  std::string skippedReason;                         // when !estimate
  RigState state = RigState::Unknown;                // of the window
  double torqueStd_Nm = 0.0;                         // sample standard deviations over the window
  double meanHookload_N = 0.0, hookloadStd_N = 0.0;  // tripping windows
  std::optional<double> meanBitDepth_m;              // over the frames that had one
};

class FrictionWindow {
 public:
  // withWell: tripping windows too (hookload; its spread limit is maxTorqueVariation).
  explicit FrictionWindow(FrictionWindowConfig c, bool withWell = false)
      : c_(c), withWell_(withWell) {}
  WindowVerdict add(const WindowSample& s);

 private:
  FrictionWindowConfig c_;
  bool withWell_;
  std::vector<WindowSample> window_;
};

}  // namespace annulus::telemetry
