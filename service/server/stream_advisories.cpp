// StreamAdvisories: telemetry frames in, advisories out, on a callback bidi reactor. Reads and
// writes alternate (one outstanding of each at most), so the reactor needs no lock of its own.
#include <atomic>
#include <cmath>
#include <memory>

#include "annulus/advisory/friction.hpp"

#include "server/advisory_service.hpp"
#include "server/telemetry.hpp"
#include "server/validation.hpp"

namespace annulus::server {
namespace {

class AdvisoryStream final
    : public grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory> {
 public:
  AdvisoryStream(AdvisoryServiceImpl& service, grpc::CallbackServerContext* ctx)
      : service_(service), timer_(service.metrics().streamAdvisories),
        frames_(&service.metrics().telemetryFrames.Add({})) {
    (void)ctx;
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) return end(grpc::Status::OK);  // the client closed its side
    if (request_.has_config()) return configure(request_.config());
    if (!request_.has_frame())
      return end(invalidArgument(InputError("kind", "each message must carry a config or a frame")));
    frames_->Increment();
    ++framesReceived_;
    ProblemList problems;
    const FrameReading reading = readFrame(request_.frame(), base_, problems);
    if (!problems.empty()) return end(invalidArgument(InputError(problems.problems())));
    if (reading.measuredTorque_Nm) {
      const grpc::Status s = updateFrictionTrend(reading);
      if (!s.ok()) return end(s);
    }
    const std::int64_t t_ms = request_.frame().time_unix_ms();
    const bool due = !lastEmitted_ms_ || interval_s_ <= 0.0 ||
                     static_cast<double>(t_ms - *lastEmitted_ms_) >= 1e3 * interval_s_;
    if (!due) return StartRead(&request_);
    const auto model = service_.store().current();
    if (!model)
      return end({grpc::StatusCode::FAILED_PRECONDITION, "no model is loaded; load one with ReloadModel"});
    response_.Clear();
    const grpc::Status s = service_.predictOn(*model, reading.point, false, response_.mutable_prediction());
    if (!s.ok()) return end(s);
    response_.set_frame_time_unix_ms(t_ms);
    response_.set_frames_received(framesReceived_);
    toProto(reading.point, response_.mutable_point());
    for (const std::string& n : reading.notes) response_.add_notes(n);
    if (reading.measuredTorque_Nm) {
      const auto& torque = response_.prediction().friction_torque_nm();
      response_.add_notes("measured torque (TQA) " + formatNumber(*reading.measuredTorque_Nm) +
                          " N m vs predicted friction torque " + formatNumber(torque.mean()) +
                          " +- " + formatNumber(torque.std()) + " N m");
    }
    if (trendEstimates_ > 0) {
      *response_.mutable_friction_trend() = trend_;
      if (trend_.alert()) response_.add_notes(trend_.message());
    }
    lastEmitted_ms_ = t_ms;
    StartWrite(&response_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) return end({grpc::StatusCode::CANCELLED, "the client stopped reading"});
    StartRead(&request_);
  }

  void OnCancel() override { cancelled_ = true; }

  void OnDone() override {
    timer_.finish(cancelled_ ? grpc::Status(grpc::StatusCode::CANCELLED, "cancelled") : finalStatus_);
    delete this;
  }

 private:
  void configure(const v1::StreamConfig& config) {
    ProblemList problems;
    problems.requireRange("config.interval_s", config.interval_s(), 0.0, 3600.0, "s");
    OperatingPoint base = toOperatingPoint(config.base_point(), "config.base_point.", problems, false);
    if (!problems.empty()) return end(invalidArgument(InputError(problems.problems())));
    problems.requireRange("config.seal_torque_Nm", config.seal_torque_nm(), 0.0, 1e5, "N m");
    problems.requireRange("config.bit_friction_coefficient", config.bit_friction_coefficient(), 0.0, 2.0, "");
    problems.requireRange("config.bit_radius_m", config.bit_radius_m(), 0.0, 1.0, "m");
    problems.requireRange("config.friction_drift_threshold", config.friction_drift_threshold(), 0.0, 1.0, "");
    problems.requireRange("config.friction_baseline_frames", config.friction_baseline_frames(), 0.0, 1e4, "");
    problems.requireRange("config.friction_smoothing", config.friction_smoothing(), 0.0, 1.0, "");
    if (!problems.empty()) return end(invalidArgument(InputError(problems.problems())));
    interval_s_ = config.interval_s();
    base_ = base;
    sealTorque_Nm_ = config.seal_torque_nm();
    bitFriction_ = config.bit_friction_coefficient();
    bitRadius_m_ = config.bit_radius_m();
    advisory::FrictionTrend::Config tc;
    if (config.friction_drift_threshold() > 0) tc.driftThreshold = config.friction_drift_threshold();
    if (config.friction_baseline_frames() > 0) tc.baselineSamples = config.friction_baseline_frames();
    if (config.friction_smoothing() > 0) tc.smoothing = config.friction_smoothing();
    frictionTrend_ = advisory::FrictionTrend(tc);
    trendEstimates_ = 0;
    trend_.Clear();
    StartRead(&request_);
  }

  // Inverts the model for the friction coefficient behind this frame's measured torque and
  // folds it into the stream's trend. A torque the model cannot explain (at a bound of its
  // friction envelope) is reported but kept out of the trend.
  grpc::Status updateFrictionTrend(const FrameReading& reading) {
    const auto model = service_.store().current();
    if (!model) return {grpc::StatusCode::FAILED_PRECONDITION, "no model is loaded; load one with ReloadModel"};
    advisory::FrictionMeasurement m;
    m.point = reading.point;
    m.surfaceTorque_Nm = *reading.measuredTorque_Nm;
    m.sealTorque_Nm = sealTorque_Nm_;
    m.bitFrictionCoefficient = bitFriction_;
    m.bitRadius_m = bitRadius_m_;
    const auto [muLo, muHi] = envelopeOf(model->info, "friction_coefficient", {0.05, 0.6});
    const Advisor& advisor = *model->advisor;
    advisory::FrictionEstimate e;
    try {
      e = advisory::estimateFriction(m, [&advisor](const OperatingPoint& p) { return advisor.predict(p); },
                                     muLo, muHi);
    } catch (const InputError& err) {
      return invalidArgument(err);
    } catch (const std::exception& err) {
      return {grpc::StatusCode::INTERNAL, std::string("friction estimate failed: ") + err.what()};
    }
    if (!std::isfinite(e.frictionCoefficient) || !std::isfinite(e.lower95) || !std::isfinite(e.upper95))
      return {grpc::StatusCode::INTERNAL, "the friction estimate is not finite"};
    ++trendEstimates_;
    trend_.mutable_latest()->set_mean(e.frictionCoefficient);
    trend_.mutable_latest()->set_std((e.upper95 - e.lower95) / (2.0 * 1.959964));
    trend_.set_latest_at_bound(e.atBound);
    trend_.set_estimates(trendEstimates_);
    if (e.atBound) return grpc::Status::OK;
    const advisory::FrictionTrend::State st = frictionTrend_.add(e.frictionCoefficient);
    trend_.set_smoothed(st.smoothed);
    trend_.set_has_baseline(st.baseline.has_value());
    trend_.set_baseline(st.baseline.value_or(0.0));
    trend_.set_drift(st.drift);
    trend_.set_alert(st.alert);
    trend_.set_message(st.message);
    return grpc::Status::OK;
  }

  void end(const grpc::Status& status) {
    finalStatus_ = status;
    Finish(status);
  }

  AdvisoryServiceImpl& service_;
  RpcTimer timer_;
  prometheus::Counter* frames_;
  v1::StreamAdvisoriesRequest request_;
  v1::Advisory response_;
  OperatingPoint base_;
  double interval_s_ = 0.0;
  std::optional<std::int64_t> lastEmitted_ms_;
  std::uint64_t framesReceived_ = 0;
  double sealTorque_Nm_ = 0.0;
  double bitFriction_ = 0.0;
  double bitRadius_m_ = 0.0;
  advisory::FrictionTrend frictionTrend_;
  v1::FrictionTrend trend_;
  std::uint64_t trendEstimates_ = 0;
  grpc::Status finalStatus_;
  std::atomic<bool> cancelled_{false};
};

}  // namespace

grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory>*
AdvisoryServiceImpl::StreamAdvisories(grpc::CallbackServerContext* ctx) {
  return new AdvisoryStream(*this, ctx);
}

}  // namespace annulus::server
