// StreamAdvisories: telemetry frames in, advisories out, on a callback bidi reactor. Reads and
// writes alternate (one outstanding of each at most), so the reactor needs no lock of its own.
#include <atomic>
#include <cmath>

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
    interval_s_ = config.interval_s();
    base_ = base;
    StartRead(&request_);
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
  grpc::Status finalStatus_;
  std::atomic<bool> cancelled_{false};
};

}  // namespace

grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory>*
AdvisoryServiceImpl::StreamAdvisories(grpc::CallbackServerContext* ctx) {
  return new AdvisoryStream(*this, ctx);
}

}  // namespace annulus::server
