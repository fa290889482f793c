#include "server/telemetry_metrics.hpp"

#include "annulus/units/units.hpp"

namespace annulus::server {

TelemetryMetrics::TelemetryMetrics(prometheus::Registry& registry)
    : issues_(prometheus::BuildCounter()
                  .Name("annulus_channel_issues_total")
                  .Help("Telemetry channel values rejected or replaced, by canonical mnemonic "
                        "(other: aliases and unknown names) and reason.")
                  .Register(registry)),
      rigState_(prometheus::BuildGauge()
                    .Name("annulus_rig_state")
                    .Help("Open telemetry streams by the rig state of their latest frame.")
                    .Register(registry)) {
  for (int i = 0; i < telemetry::kRigStateCount; ++i)
    states_[static_cast<std::size_t>(i)] =
        &rigState_.Add({{"state", telemetry::toString(static_cast<telemetry::RigState>(i))}});
}

void TelemetryMetrics::record(const telemetry::Advisory& a) {
  for (const telemetry::ChannelIssue& i : a.issues) {
    const std::string m = units::findChannel(i.mnemonic) ? i.mnemonic : "other";
    issues_.Add({{"mnemonic", m}, {"reason", telemetry::toString(i.reason)}}).Increment();
  }
}

void TelemetryMetrics::enter(telemetry::RigState s) {
  states_[static_cast<std::size_t>(s)]->Increment();
}

void TelemetryMetrics::leave(telemetry::RigState s) {
  states_[static_cast<std::size_t>(s)]->Decrement();
}

}  // namespace annulus::server
