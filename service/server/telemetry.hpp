#pragma once
// Telemetry frames (WITS/WITSML mnemonic + value + Energistics unit) -> an SI operating point,
// converted through the one units module (annulus/units/units.hpp).
#include <optional>
#include <string>
#include <vector>

#include "annulus/advisory/types.hpp"
#include "annulus/core/error.hpp"
#include "annulus/v1/advisory.pb.h"

namespace annulus::server {

struct FrameReading {
  OperatingPoint point;                   // base point with the frame's channels applied
  std::optional<double> measuredTorque_Nm;  // TQA, when sent
  std::vector<std::string> notes;          // channels carried but not model inputs
};

// Every bad channel is recorded in `problems` under "frame.channels[i]...": unknown mnemonic or
// unit, non-finite value, a channel sent twice; the resulting point is range-checked too.
FrameReading readFrame(const v1::TelemetryFrame& frame, const OperatingPoint& base,
                       ProblemList& problems);

}  // namespace annulus::server
