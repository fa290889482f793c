#pragma once
// Telemetry series (docs/interfaces.md "Metrics"): annulus_channel_issues_total{mnemonic,reason},
// the mnemonic label bounded to the known channels plus "other", annulus_rig_state{state}, the
// number of open telemetry streams in each rig state, and the latest stream figures:
// annulus_stream_torque_newton_metres{quantity=measured|predicted|predicted_sd} and
// annulus_stream_friction_coefficient{quantity=estimate|trend}.
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/registry.h>

#include <array>

#include "annulus/telemetry/pipeline.hpp"

namespace annulus::server {

class TelemetryMetrics {
 public:
  explicit TelemetryMetrics(prometheus::Registry& registry);
  // The issues of one advisory, and the stream's move from `previous` to its state (nothing:
  // the stream's first frame).
  void record(const telemetry::Advisory& a);
  void enter(telemetry::RigState s);
  void leave(telemetry::RigState s);

 private:
  prometheus::Family<prometheus::Counter>& issues_;
  prometheus::Family<prometheus::Gauge>& rigState_;
  // The latest stream figures, for the live panels: measured surface torque against the predicted
  // friction torque and its sd, and the friction estimate and its trend.
  prometheus::Family<prometheus::Gauge>& torque_;
  prometheus::Family<prometheus::Gauge>& friction_;
  prometheus::Gauge *measured_, *predicted_, *predictedSd_, *estimate_, *trend_;
  std::array<prometheus::Gauge*, telemetry::kRigStateCount> states_{};
};

// Follows one stream's rig state in the gauge; leaves it when the stream ends.
class RigStateTracker {
 public:
  explicit RigStateTracker(TelemetryMetrics& m) : m_(m) {}
  ~RigStateTracker() {
    if (current_ >= 0) m_.leave(static_cast<telemetry::RigState>(current_));
  }
  RigStateTracker(const RigStateTracker&) = delete;
  RigStateTracker& operator=(const RigStateTracker&) = delete;
  void update(telemetry::RigState s) {
    if (current_ == static_cast<int>(s)) return;
    if (current_ >= 0) m_.leave(static_cast<telemetry::RigState>(current_));
    m_.enter(s);
    current_ = static_cast<int>(s);
  }

 private:
  TelemetryMetrics& m_;
  int current_ = -1;  // the RigState entered, -1 before the first frame
};

}  // namespace annulus::server
