#pragma once
// Broomstick: pick-up, slack-off and rotating hookload and rotating torque against bit depth for
// a set of friction coefficients (docs/torque-drag.md sec. 4), and measured points to lay over it.
#include <optional>
#include <string>
#include <vector>

#include "annulus/well/torque_drag.hpp"

namespace annulus::well {

struct BroomstickPoint {
  double bitDepth_m;
  double friction;  // the coefficient used in every hole section
  double pickUpHookload_N;
  double slackOffHookload_N;
  double rotatingHookload_N;
  double rotatingTorque_Nm;
};

// from, from + step, ... up to to (inclusive within 1e-9 step); InputError naming `path` when
// step <= 0, to < from, or more than 100000 depths.
std::vector<double> depthRange(double from_m, double to_m, double step_m,
                               const std::string& path = "depths");

// Every (depth, friction) pair, depth-major. Depths must lie in (0, hole bottom].
std::vector<BroomstickPoint> broomstick(const Well& w, const std::vector<double>& frictions,
                                        const std::vector<double>& depths_m,
                                        const TorqueDragOptions& o = {});

// A measurement at a bit depth; any of the four figures may be missing.
struct MeasuredPoint {
  double bitDepth_m;
  std::optional<double> pickUpHookload_N, slackOffHookload_N, rotatingHookload_N, rotatingTorque_Nm;
};
// CSV with a header row: bit_depth_m and any of pick_up_hookload_N, slack_off_hookload_N,
// rotating_hookload_N, rotating_torque_Nm (SI; an empty cell is a missing value). InputError
// naming "<path>:<line>.<column>" for a bad cell, or the unknown column.
std::vector<MeasuredPoint> loadMeasuredCsv(const std::string& path);
std::vector<MeasuredPoint> parseMeasuredCsv(const std::string& text, const std::string& source);

}  // namespace annulus::well
