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
                    .Register(registry)),
      torque_(prometheus::BuildGauge()
                  .Name("annulus_stream_torque_newton_metres")
                  .Help("Latest telemetry frame: measured surface torque (TQA), and the "
                        "predicted friction torque with its sd.")
                  .Register(registry)),
      friction_(prometheus::BuildGauge()
                    .Name("annulus_stream_friction_coefficient")
                    .Help("Latest friction coefficient back-calculated from a telemetry stream, "
                          "and its smoothed trend.")
                    .Register(registry)),
      measured_(&torque_.Add({{"quantity", "measured"}})),
      predicted_(&torque_.Add({{"quantity", "predicted"}})),
      predictedSd_(&torque_.Add({{"quantity", "predicted_sd"}})),
      estimate_(&friction_.Add({{"quantity", "estimate"}})),
      trend_(&friction_.Add({{"quantity", "trend"}})) {
  for (int i = 0; i < telemetry::kRigStateCount; ++i)
    states_[static_cast<std::size_t>(i)] =
        &rigState_.Add({{"state", telemetry::toString(static_cast<telemetry::RigState>(i))}});
}

void TelemetryMetrics::record(const telemetry::Advisory& a) {
  for (const telemetry::ChannelIssue& i : a.issues) {
    const std::string m = units::findChannel(i.mnemonic) ? i.mnemonic : "other";
    issues_.Add({{"mnemonic", m}, {"reason", telemetry::toString(i.reason)}}).Increment();
  }
  if (a.measuredTorque_Nm) measured_->Set(*a.measuredTorque_Nm);
  if (a.prediction) {
    predicted_->Set(a.prediction->frictionTorque_Nm.mean);
    predictedSd_->Set(a.prediction->frictionTorque_Nm.std);
  }
  if (a.friction.latest) estimate_->Set(a.friction.latest->frictionCoefficient);
  if (a.friction.trend) trend_->Set(a.friction.trend->smoothed);
}

void TelemetryMetrics::enter(telemetry::RigState s) {
  states_[static_cast<std::size_t>(s)]->Increment();
}

void TelemetryMetrics::leave(telemetry::RigState s) {
  states_[static_cast<std::size_t>(s)]->Decrement();
}

}  // namespace annulus::server
