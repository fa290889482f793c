#include "server/telemetry.hpp"

#include "server/torque_drag_rpc.hpp"
#include "server/validation.hpp"

namespace annulus::server {

namespace {

constexpr std::size_t kMaxTelemetryYaml_bytes = 64 * 1024;
constexpr std::size_t kMaxReportedProblems = 20;

void toProto(const telemetry::ChannelIssue& i, v1::ChannelIssue* out) {
  out->set_mnemonic(i.mnemonic);
  if (i.value) out->set_value(*i.value);
  out->set_unit(i.unit);
  out->set_reason(telemetry::toString(i.reason));
  out->set_detail(i.detail);
}

void toProto(const telemetry::FrictionReport& f, v1::FrictionTrend* out) {
  const advisory::FrictionEstimate& e = *f.newest;
  out->mutable_latest()->set_mean(e.frictionCoefficient);
  out->mutable_latest()->set_std((e.upper95 - e.lower95) / (2.0 * 1.959964));
  out->set_latest_at_bound(e.atBound);
  out->set_estimates(f.estimates);
  if (f.wellNewest) {
    out->mutable_latest()->set_std(f.wellNewest->sigma);  // the calibration's own 1 sigma
    out->set_latest_operation(f.wellNewest->operation);
    out->set_latest_bit_depth_m(f.wellNewest->bitDepth_m);
    out->set_latest_hole(f.wellNewest->openHole ? "open" : "cased");
  }
  if (!f.trend) return;
  out->set_smoothed(f.trend->smoothed);
  out->set_has_baseline(f.trend->baseline.has_value());
  out->set_baseline(f.trend->baseline.value_or(0.0));
  out->set_drift(f.trend->drift);
  out->set_alert(f.trend->alert);
  out->set_message(f.trend->message);
}

}  // namespace

telemetry::Frame fromProto(const v1::TelemetryFrame& frame) {
  telemetry::Frame f;
  if (frame.time_unix_ms() >= 0) f.time_unix_ms = frame.time_unix_ms();
  f.channels.reserve(static_cast<std::size_t>(frame.channels_size()));
  for (const v1::TelemetryChannel& c : frame.channels()) {
    telemetry::RawChannel r;
    r.mnemonic = c.mnemonic();
    r.unit = c.unit();
    if (!c.empty()) r.value = c.value();
    f.channels.push_back(std::move(r));
  }
  return f;
}

StreamSetup streamSetupFromProto(const v1::StreamConfig& config, ProblemList& problems,
                                 std::shared_ptr<const well::Well> serverWell) {
  StreamSetup s;
  s.settings.well = std::move(serverWell);
  if (!config.well_yaml().empty()) {
    try {
      s.settings.well =
          std::make_shared<const well::Well>(wellFromYaml(config.well_yaml(), "config.well_yaml"));
    } catch (const InputError& e) {
      const auto& all = e.problems();
      for (std::size_t i = 0; i < all.size() && i < kMaxReportedProblems; ++i)
        problems.add(all[i].path, all[i].message);
      if (all.size() > kMaxReportedProblems)
        problems.add("config.well_yaml",
                     "and " + std::to_string(all.size() - kMaxReportedProblems) + " more problems");
    }
  }
  problems.requireRange("config.block_weight_N", config.block_weight_n(), 0.0, 1e7, "N");
  s.settings.blockWeight_N = config.block_weight_n();
  problems.requireRange("config.interval_s", config.interval_s(), 0.0, 3600.0, "s");
  s.settings.base = toOperatingPoint(config.base_point(), "config.base_point.", problems, false);
  problems.requireRange("config.seal_torque_Nm", config.seal_torque_nm(), 0.0, 1e5, "N m");
  problems.requireRange("config.bit_friction_coefficient", config.bit_friction_coefficient(), 0.0,
                        2.0, "");
  problems.requireRange("config.bit_radius_m", config.bit_radius_m(), 0.0, 1.0, "m");
  problems.requireRange("config.friction_drift_threshold", config.friction_drift_threshold(), 0.0,
                        1.0, "");
  problems.requireRange("config.friction_baseline_frames", config.friction_baseline_frames(), 0.0,
                        1e4, "");
  problems.requireRange("config.friction_smoothing", config.friction_smoothing(), 0.0, 1.0, "");
  problems.requireRange("config.friction_window_frames", config.friction_window_frames(), 0.0, 1e4,
                        "");
  s.settings.interval_s = config.interval_s();
  s.settings.sealTorque_Nm = config.seal_torque_nm();
  s.settings.bitFrictionCoefficient = config.bit_friction_coefficient();
  s.settings.bitRadius_m = config.bit_radius_m();
  if (config.friction_drift_threshold() > 0)
    s.settings.trend.driftThreshold = config.friction_drift_threshold();
  if (config.friction_baseline_frames() > 0)
    s.settings.trend.baselineSamples = config.friction_baseline_frames();
  if (config.friction_smoothing() > 0) s.settings.trend.smoothing = config.friction_smoothing();
  s.telemetry = telemetry::defaultTelemetryConfig();
  if (config.telemetry_yaml().size() > kMaxTelemetryYaml_bytes) {
    problems.add("config.telemetry_yaml", "is " + std::to_string(config.telemetry_yaml().size()) +
                                              " bytes; at most 65536 allowed");
  } else if (!config.telemetry_yaml().empty()) {
    try {
      s.telemetry =
          telemetry::telemetryConfigFromText(config.telemetry_yaml(), "config.telemetry_yaml");
    } catch (const InputError& e) {
      // Bounded: a map with thousands of bad keys must not make a huge error.
      const auto& all = e.problems();
      for (std::size_t i = 0; i < all.size() && i < kMaxReportedProblems; ++i)
        problems.add(all[i].path, all[i].message);
      if (all.size() > kMaxReportedProblems)
        problems.add("config.telemetry_yaml",
                     "and " + std::to_string(all.size() - kMaxReportedProblems) + " more problems");
    }
  }
  if (config.friction_window_frames() > 0)
    s.telemetry.friction.frames = config.friction_window_frames();
  return s;
}

void toProto(const telemetry::Advisory& a, v1::Advisory* out) {
  out->set_frame_time_unix_ms(a.time_unix_ms.value_or(0));
  out->set_frames_received(a.framesReceived);
  toProto(a.point, out->mutable_point());
  if (a.prediction) toProto(*a.prediction, out->mutable_prediction());
  out->set_prediction_error(a.predictionError);
  for (const std::string& n : a.notes) out->add_notes(n);
  if (a.friction.newest) toProto(a.friction, out->mutable_friction_trend());
  for (const telemetry::ChannelIssue& i : a.issues) toProto(i, out->add_channel_issues());
  out->set_channel_issues_omitted(a.issuesOmitted);
  out->set_rig_state(telemetry::toString(a.rigState));
  out->set_friction_skipped_reason(a.friction.skippedReason);
  if (a.measuredTorque_Nm) out->set_measured_torque_nm(*a.measuredTorque_Nm);
  out->set_well_name(a.wellName);
  if (a.well) {
    v1::WellSurfaceFigure* w = out->mutable_well();
    w->set_operation(a.well->operation);
    w->set_bit_depth_m(a.well->bitDepth_m);
    if (a.well->torque) {
      w->set_expected_surface_torque_nm(a.well->expected);
      w->set_expected_surface_torque_sigma_nm(a.well->expectedSigma);
    } else {
      w->set_expected_hookload_n(a.well->expected);
    }
    if (a.well->measured) w->set_measured(*a.well->measured);
    w->set_section_note(a.well->sectionNote);
  }
}

}  // namespace annulus::server
