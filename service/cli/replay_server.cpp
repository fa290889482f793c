#include "cli/replay_server.hpp"

#include "annulus/core/error.hpp"

#ifdef ANNULUS_HAVE_SERVER
#include <grpcpp/grpcpp.h>

#include "annulus/v1/advisory.grpc.pb.h"
#include "cli/replay_record.hpp"
#include "server/validation.hpp"
#endif

namespace annulus::cli {

#ifdef ANNULUS_HAVE_SERVER
namespace {

OperatingPoint fromProto(const v1::OperatingPoint& p) {
  OperatingPoint o;
  o.rotarySpeed_rpm = p.rotary_speed_rpm();
  o.feedForce_N = p.feed_force_n();
  o.flowRate_L_min = p.flow_rate_l_min();
  o.kinematicViscosity_m2_s = p.kinematic_viscosity_m2_s();
  o.density_kg_m3 = p.density_kg_m3();
  o.frictionCoefficient = p.friction_coefficient();
  o.formationModulus_Pa = p.formation_modulus_pa();
  o.pumpPressure_Pa = p.pump_pressure_pa();
  return o;
}

void fillFromProto(const v1::Advisory& a, ReplayRecord& r) {
  r.rigState = a.rig_state();
  r.point = fromProto(a.point());
  if (a.has_prediction()) {
    const auto& t = a.prediction().friction_torque_nm();
    r.predictedTorque_Nm = Estimate{t.mean(), t.std()};
    if (a.prediction().resonance().level() == v1::RISK_LEVEL_HIGH)
      r.alerts.push_back("lateral resonance risk HIGH");
    if (!a.prediction().in_envelope()) r.alerts.push_back("outside the calibrated envelope");
  } else {
    r.alerts.push_back("no prediction: " + a.prediction_error());
  }
  if (a.has_measured_torque_nm()) r.measuredTorque_Nm = a.measured_torque_nm();
  if (a.friction_skipped_reason().empty() && a.has_friction_trend())
    r.frictionEstimate = a.friction_trend().latest().mean();
  r.frictionNote = a.friction_skipped_reason();
  if (a.friction_trend().alert()) r.alerts.push_back(a.friction_trend().message());
  for (const v1::ChannelIssue& i : a.channel_issues()) {
    r.issues.push_back(describeIssue(
        i.mnemonic(), i.reason(), i.has_value() ? std::optional<double>(i.value()) : std::nullopt,
        i.unit(), i.detail()));
    r.issueReasons.push_back(i.reason());
  }
  r.issuesOmitted = a.channel_issues_omitted();
  if (r.frictionEstimate && !a.friction_trend().latest_operation().empty()) {
    r.frictionBitDepth_m = a.friction_trend().latest_bit_depth_m();
    r.frictionSigma = a.friction_trend().latest().std();
    r.frictionOperation = a.friction_trend().latest_operation();
    r.frictionHole = a.friction_trend().latest_hole();
    r.frictionAtBound = a.friction_trend().latest_at_bound();
  }
  if (a.has_well()) {
    const v1::WellSurfaceFigure& w = a.well();
    const bool torque = w.operation() == "rotating_off_bottom" || w.operation() == "drilling";
    r.wellOperation = w.operation();
    r.wellExpected = torque ? w.expected_surface_torque_nm() : w.expected_hookload_n();
    if (w.has_measured()) r.wellMeasured = w.measured();
  }
}

class GrpcStream final : public RemoteStream {
 public:
  GrpcStream(const std::string& address, const OperatingPoint& base, const std::string& mapYaml,
             const std::string& wellYaml, double blockWeight_N)
      : stub_(v1::AdvisoryService::NewStub(
            grpc::CreateChannel(address, grpc::InsecureChannelCredentials()))),
        stream_(stub_->StreamAdvisories(&ctx_)) {
    v1::StreamAdvisoriesRequest cfg;
    server::toProto(base, cfg.mutable_config()->mutable_base_point());
    cfg.mutable_config()->set_telemetry_yaml(mapYaml);
    cfg.mutable_config()->set_well_yaml(wellYaml);
    cfg.mutable_config()->set_block_weight_n(blockWeight_N);
    if (!stream_->Write(cfg)) fail();
  }
  void answer(const telemetry::Frame& f, ReplayRecord& r) override {
    v1::StreamAdvisoriesRequest req;
    v1::TelemetryFrame* tf = req.mutable_frame();
    tf->set_time_unix_ms(f.time_unix_ms.value_or(-1));
    for (const telemetry::RawChannel& c : f.channels) {
      v1::TelemetryChannel* pc = tf->add_channels();
      pc->set_mnemonic(c.mnemonic);
      pc->set_unit(c.unit);
      if (c.value && !c.sourceNull)
        pc->set_value(*c.value);
      else
        pc->set_empty(true);
    }
    v1::Advisory a;
    if (!stream_->Write(req) || !stream_->Read(&a)) fail();
    fillFromProto(a, r);
  }
  void finish() override {
    stream_->WritesDone();
    v1::Advisory a;
    while (stream_->Read(&a)) {
    }
    const grpc::Status s = stream_->Finish();
    if (!s.ok()) throw std::runtime_error("StreamAdvisories ended: " + s.error_message());
  }

 private:
  [[noreturn]] void fail() {
    const grpc::Status s = stream_->Finish();
    if (s.error_code() == grpc::StatusCode::INVALID_ARGUMENT)
      throw InputError("--server", "the server refused the stream: " + s.error_message());
    throw std::runtime_error("StreamAdvisories failed: " + s.error_message());
  }
  grpc::ClientContext ctx_;
  std::unique_ptr<v1::AdvisoryService::Stub> stub_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::StreamAdvisoriesRequest, v1::Advisory>> stream_;
};

}  // namespace

std::unique_ptr<RemoteStream> openRemoteStream(const std::string& address,
                                               const OperatingPoint& base,
                                               const std::string& mapYaml,
                                               const std::string& wellYaml, double blockWeight_N) {
  return std::make_unique<GrpcStream>(address, base, mapYaml, wellYaml, blockWeight_N);
}
#else
std::unique_ptr<RemoteStream> openRemoteStream(const std::string&, const OperatingPoint&,
                                               const std::string&, const std::string&, double) {
  throw InputError("--server", "this build of annulus has no gRPC client (ANNULUS_BUILD_SERVICE)");
}
#endif

}  // namespace annulus::cli
