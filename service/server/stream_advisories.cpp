// StreamAdvisories: telemetry frames in, advisories out, on a callback bidi reactor. Reads and
// writes alternate (one outstanding of each at most), so the reactor needs no lock of its own.
// All conditioning, rig state and friction logic is the engine's telemetry pipeline (the same one
// `annulus replay` and the WITS0 adapter drive); this file only moves messages.
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>

#include "server/advisory_service.hpp"
#include "server/telemetry.hpp"
#include "server/telemetry_metrics.hpp"
#include "server/validation.hpp"

namespace annulus::server {
namespace {

class AdvisoryStream final
    : public grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory> {
 public:
  AdvisoryStream(AdvisoryServiceImpl& service, grpc::CallbackServerContext* ctx)
      : service_(service),
        timer_(service.metrics().streamAdvisories),
        frames_(&service.metrics().telemetryFrames.Add({{"source", "grpc"}})),
        rigState_(service.metrics().telemetry) {
    (void)ctx;
    StartRead(&request_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) return end(grpc::Status::OK);  // the client closed its side
    if (request_.has_config()) return configure(request_.config());
    if (!request_.has_frame())
      return end(
          invalidArgument(InputError("kind", "each message must carry a config or a frame")));
    frames_->Increment();
    const auto model = service_.store().current();
    if (!model)
      return end(
          {grpc::StatusCode::FAILED_PRECONDITION, "no model is loaded; load one with ReloadModel"});
    if (!pipeline_) {
      telemetry::StreamSettings settings;
      settings.well = service_.well();
      start(telemetry::defaultTelemetryConfig(), settings);
    }
    const auto start = std::chrono::steady_clock::now();
    const telemetry::Advisory a = pipeline_->process(fromProto(request_.frame()), *model->advisor);
    rigState_.update(a.rigState);
    service_.metrics().telemetry.record(a);
    if (!a.emitted) return StartRead(&request_);
    if (boardId_) service_.metrics().wellBoard.record(boardId_, a);
    if (a.prediction) {
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      service_.metrics().recordPrediction(*a.prediction, seconds);
    }
    response_.Clear();
    toProto(a, &response_);
    StartWrite(&response_);
  }

  void OnWriteDone(bool ok) override {
    if (!ok) return end({grpc::StatusCode::CANCELLED, "the client stopped reading"});
    StartRead(&request_);
  }

  void OnCancel() override { cancelled_ = true; }

  void OnDone() override {
    timer_.finish(cancelled_ ? grpc::Status(grpc::StatusCode::CANCELLED, "cancelled")
                             : finalStatus_);
    delete this;
  }

 private:
  // A StreamConfig (re)starts the pipeline; a malformed one ends the stream, naming each field.
  void configure(const v1::StreamConfig& config) {
    ProblemList problems;
    StreamSetup setup = streamSetupFromProto(config, problems, service_.well());
    if (problems.empty()) {
      try {
        start(std::move(setup.telemetry), setup.settings);
      } catch (const InputError& e) {
        for (const InputProblem& p : e.problems()) problems.add("config." + p.path, p.message);
      }
    }
    if (!problems.empty()) return end(invalidArgument(InputError(problems.problems())));
    StartRead(&request_);
  }

  // A stream with a well shows on the dashboard's broomstick (the latest such stream).
  void start(telemetry::TelemetryConfig config, const telemetry::StreamSettings& settings) {
    pipeline_.emplace(std::move(config), settings);
    boardId_ = settings.well ? service_.metrics().wellBoard.show(settings.well) : 0;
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
  std::optional<telemetry::Pipeline> pipeline_;
  std::uint64_t boardId_ = 0;  // the dashboard's id for this stream; 0: no well
  RigStateTracker rigState_;
  grpc::Status finalStatus_;
  std::atomic<bool> cancelled_{false};
};

}  // namespace

grpc::ServerBidiReactor<v1::StreamAdvisoriesRequest, v1::Advisory>*
AdvisoryServiceImpl::StreamAdvisories(grpc::CallbackServerContext* ctx) {
  return new AdvisoryStream(*this, ctx);
}

}  // namespace annulus::server
