// Integration tests of the gRPC service: an in-process annulus::server::Server on free loopback
// ports and real gRPC clients. The model is tests/fixtures/analytic-model.json, a TEST FIXTURE
// calibrated on an analytic case (not the shipped model).
#include <arpa/inet.h>
#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "annulus/advisory/advisor.hpp"
#include "annulus/units/units.hpp"
#include "annulus/v1/advisory.grpc.pb.h"
#include "annulus/v1/recomputation.grpc.pb.h"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "server/server.hpp"
#include "support/test_server.hpp"

namespace fs = std::filesystem;
using annulus::server::Server;
using annulus::server::ServerConfig;
namespace v1 = annulus::v1;

namespace {

using annulus::test::contains;
using annulus::test::httpGet;
using annulus::test::violatedFields;

const std::string kFixtureModel = annulus::test::fixtureModelPath();

fs::path freshDir(const std::string& name) {
  return annulus::test::freshDir("annulus-service", name);
}

ServerConfig testConfig(const std::string& name, const std::string& model = kFixtureModel) {
  ServerConfig c = annulus::test::testServerConfig(freshDir(name).string(), model);
  c.dashboardSamplePeriod_s = 0.2;
  return c;
}

std::unique_ptr<v1::AdvisoryService::Stub> advisoryStub(const Server& s) {
  return v1::AdvisoryService::NewStub(annulus::test::channelTo(s));
}

void withDeadline(grpc::ClientContext& ctx, double seconds = 5.0) {
  annulus::test::withDeadline(ctx, seconds);
}

v1::OperatingPoint benchmarkPoint() {
  v1::OperatingPoint p;
  p.set_rotary_speed_rpm(600);
  p.set_feed_force_n(10000);
  p.set_flow_rate_l_min(50);
  p.set_kinematic_viscosity_m2_s(1e-6);
  p.set_density_kg_m3(1000);
  p.set_friction_coefficient(0.3621);
  p.set_formation_modulus_pa(52e9);
  p.set_pump_pressure_pa(0.5e6);
  return p;
}

grpc::health::v1::HealthCheckResponse::ServingStatus health(const Server& s,
                                                            const std::string& service = "") {
  auto stub = grpc::health::v1::Health::NewStub(annulus::test::channelTo(s));
  grpc::ClientContext ctx;
  withDeadline(ctx);
  grpc::health::v1::HealthCheckRequest req;
  req.set_service(service);
  grpc::health::v1::HealthCheckResponse resp;
  const grpc::Status st = stub->Check(&ctx, req, &resp);
  EXPECT_TRUE(st.ok()) << st.error_message();
  return resp.status();
}

std::string runCapture(const std::string& cmd, int* exitCode) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) {
    *exitCode = -1;
    return out;
  }
  char buf[4096];
  for (std::size_t n; (n = fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
  const int st = pclose(p);
  *exitCode = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

}  // namespace

TEST(ServiceTest, PredictOverGrpcEqualsTheInProcessAdvisor) {
  Server server(testConfig("predict"));
  auto stub = advisoryStub(server);
  v1::PredictRequest req;
  *req.mutable_point() = benchmarkPoint();
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  const grpc::Status st = stub->Predict(&ctx, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();

  // The service is a thin adapter: the numbers are the engine's, bit for bit.
  const auto advisor = annulus::Advisor::fromFile(kFixtureModel);
  annulus::OperatingPoint point;
  point.rotarySpeed_rpm = 600;
  point.feedForce_N = 10000;
  point.flowRate_L_min = 50;
  point.kinematicViscosity_m2_s = 1e-6;
  point.density_kg_m3 = 1000;
  point.frictionCoefficient = 0.3621;
  point.formationModulus_Pa = 52e9;
  point.pumpPressure_Pa = 0.5e6;
  const annulus::Prediction direct = advisor->predict(point);
  const v1::Prediction& p = resp.prediction();
  EXPECT_EQ(p.friction_torque_nm().mean(), direct.frictionTorque_Nm.mean);
  EXPECT_EQ(p.friction_torque_nm().std(), direct.frictionTorque_Nm.std);
  EXPECT_EQ(p.deviation_angle_deg().mean(), direct.deviationAngle_deg.mean);
  EXPECT_EQ(p.contact_force_n().mean(), direct.contactForce_N.mean);
  EXPECT_EQ(p.tree_j().mean(), direct.tree_J.mean);
  EXPECT_EQ(p.sfed_j_per_m().mean(), direct.sfed_J_per_m.mean);
  ASSERT_EQ(p.modes_size(), static_cast<int>(direct.modes.size()));
  for (int i = 0; i < p.modes_size(); ++i)
    EXPECT_EQ(p.modes(i).frequency_hz(), direct.modes[static_cast<std::size_t>(i)].frequency_Hz);
  EXPECT_EQ(p.resonance().nearest_mode(), direct.risk.nearestMode);
  EXPECT_EQ(p.in_envelope(), direct.inEnvelope);
  EXPECT_EQ(p.model_name(), direct.modelName);
  EXPECT_EQ(p.model_version(), direct.modelVersion);
  EXPECT_TRUE(std::isfinite(p.friction_torque_nm().mean()));
  EXPECT_GT(p.friction_torque_nm().std(), 0.0);
}

TEST(ServiceTest, BadFieldsAreInvalidArgumentNamingEachField) {
  Server server(testConfig("invalid"));
  auto stub = advisoryStub(server);
  v1::PredictRequest req;
  *req.mutable_point() = benchmarkPoint();
  req.mutable_point()->set_rotary_speed_rpm(std::numeric_limits<double>::quiet_NaN());
  req.mutable_point()->set_density_kg_m3(-5);
  req.mutable_point()->set_friction_coefficient(std::numeric_limits<double>::infinity());
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  const grpc::Status st = stub->Predict(&ctx, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const auto fields = violatedFields(st);
  EXPECT_EQ(fields.size(), 3u);
  EXPECT_TRUE(contains(fields, "point.rotary_speed_rpm"));
  EXPECT_TRUE(contains(fields, "point.density_kg_m3"));
  EXPECT_TRUE(contains(fields, "point.friction_coefficient"));

  // Missing required field.
  v1::PredictRequest empty;
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  const grpc::Status st2 = stub->Predict(&ctx2, empty, &resp);
  EXPECT_EQ(st2.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st2), "point.rotary_speed_rpm"));
}

TEST(ServiceTest, StrictEnvelopeIsOutOfRangeOutsideTheCalibratedBox) {
  Server server(testConfig("strict"));
  auto stub = advisoryStub(server);
  v1::PredictRequest req;
  *req.mutable_point() = benchmarkPoint();
  req.mutable_point()->set_rotary_speed_rpm(2500);  // physical, but outside the fixture's box
  v1::PredictResponse resp;
  {
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->Predict(&ctx, req, &resp);
    ASSERT_TRUE(st.ok()) << st.error_message();
    EXPECT_FALSE(resp.prediction().in_envelope());
    EXPECT_GT(resp.prediction().out_of_envelope_size(), 0);
  }
  req.set_strict_envelope(true);
  grpc::ClientContext ctx;
  withDeadline(ctx);
  EXPECT_EQ(stub->Predict(&ctx, req, &resp).error_code(), grpc::StatusCode::OUT_OF_RANGE);
}

TEST(ServiceTest, WithoutAModelHealthIsNotServingAndPredictIsFailedPrecondition) {
  ServerConfig c = testConfig("nomodel", "");
  c.modelsDir = fs::path(kFixtureModel).parent_path().string();  // ReloadModel reads only there
  Server server(c);
  EXPECT_EQ(health(server), grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(health(server, "annulus.v1.AdvisoryService"),
            grpc::health::v1::HealthCheckResponse::NOT_SERVING);
  auto stub = advisoryStub(server);
  v1::PredictRequest req;
  *req.mutable_point() = benchmarkPoint();
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  EXPECT_EQ(stub->Predict(&ctx, req, &resp).error_code(), grpc::StatusCode::FAILED_PRECONDITION);

  // Loading a model over the API makes it SERVING, and the data dir remembers it.
  v1::ReloadModelRequest rr;
  rr.set_path(kFixtureModel);
  v1::ReloadModelResponse rresp;
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  ASSERT_TRUE(stub->ReloadModel(&ctx2, rr, &rresp).ok());
  EXPECT_EQ(rresp.previous_version(), "");
  EXPECT_EQ(health(server), grpc::health::v1::HealthCheckResponse::SERVING);
  EXPECT_TRUE(fs::exists(fs::path(c.dataDir) / "active-model"));
}

TEST(ServiceTest, ModelsAreListedAndUnknownNamesAreNotFound) {
  Server server(testConfig("models"));
  EXPECT_EQ(health(server), grpc::health::v1::HealthCheckResponse::SERVING);
  auto stub = advisoryStub(server);
  v1::ListModelsResponse list;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  ASSERT_TRUE(stub->ListModels(&ctx, {}, &list).ok());
  ASSERT_EQ(list.models_size(), 1);
  EXPECT_TRUE(list.models(0).active());
  EXPECT_FALSE(list.models(0).version().empty());
  EXPECT_GT(list.models(0).envelope_size(), 0);
  v1::GetModelRequest get;
  get.set_name("no-such-model");
  v1::ModelInfo info;
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  EXPECT_EQ(stub->GetModel(&ctx2, get, &info).error_code(), grpc::StatusCode::NOT_FOUND);
  get.set_name(list.models(0).name());
  grpc::ClientContext ctx3;
  withDeadline(ctx3);
  ASSERT_TRUE(stub->GetModel(&ctx3, get, &info).ok());
  EXPECT_EQ(info.version(), list.models(0).version());
}

TEST(ServiceTest, ReloadNeedsTheBearerTokenWhenOneIsConfigured) {
  ServerConfig c = testConfig("token");
  c.bearerToken = "s3cret-token";
  c.auth = annulus::server::AuthMode::Mutating;
  Server server(c);
  auto stub = advisoryStub(server);
  v1::ReloadModelRequest req;
  v1::ReloadModelResponse resp;
  auto call = [&](const std::string& authorization) {
    grpc::ClientContext ctx;
    withDeadline(ctx);
    if (!authorization.empty()) ctx.AddMetadata("authorization", authorization);
    return stub->ReloadModel(&ctx, req, &resp).error_code();
  };
  EXPECT_EQ(call(""), grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(call("Bearer wrong"), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(call("Bearer s3cret-token-and-more"), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_EQ(call("Bearer s3cret-token"), grpc::StatusCode::OK);
  // The recomputation API checks the token before it looks at the request.
  auto recomp = v1::RecomputationService::NewStub(
      grpc::CreateChannel(server.grpcTarget(), grpc::InsecureChannelCredentials()));
  v1::SubmitRecomputationRequest sreq;
  v1::Recomputation job;
  {
    grpc::ClientContext c1;
    withDeadline(c1);
    EXPECT_EQ(recomp->SubmitRecomputation(&c1, sreq, &job).error_code(),
              grpc::StatusCode::UNAUTHENTICATED);
    grpc::ClientContext c2;
    withDeadline(c2);
    c2.AddMetadata("authorization", "Bearer s3cret-token");
    const grpc::Status s2 = recomp->SubmitRecomputation(&c2, sreq, &job);
    EXPECT_EQ(s2.error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);  // neither a point nor a scenario
    EXPECT_NE(s2.error_message().find("recomputation.point"), std::string::npos)
        << s2.error_message();
  }
  // Reads stay open.
  v1::ListModelsResponse list;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  EXPECT_TRUE(stub->ListModels(&ctx, {}, &list).ok());
}

TEST(ServiceTest, ABadModelFileIsRejectedWithTheReasonAndTheOldModelKeepsServing) {
  const fs::path dir = freshDir("badmodel");
  ServerConfig bc = testConfig("badmodel-srv");
  bc.modelsDir = dir.string();
  Server server(bc);
  auto stub = advisoryStub(server);
  const std::string versionBefore = server.models().current()->info.version;
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"truncated.json", "{\"schema_version\": \"annulus-rom/1\", \"name\": "},
      {"empty.json", ""},
      {"wrong.json", "{\"hello\": 1}"}};
  for (const auto& [name, text] : bad) {
    std::ofstream(dir / name) << text;
    v1::ReloadModelRequest req;
    req.set_path((dir / name).string());
    v1::ReloadModelResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->ReloadModel(&ctx, req, &resp);
    EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << name;
    EXPECT_NE(st.error_message().find("rejected"), std::string::npos) << st.error_message();
    EXPECT_FALSE(violatedFields(st).empty()) << name;
  }
  {
    v1::ReloadModelRequest req;
    req.set_path((dir / "does-not-exist.json").string());
    v1::ReloadModelResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    EXPECT_EQ(stub->ReloadModel(&ctx, req, &resp).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  }
  EXPECT_EQ(server.models().current()->info.version, versionBefore);
  EXPECT_EQ(health(server), grpc::health::v1::HealthCheckResponse::SERVING);
  v1::PredictRequest preq;
  *preq.mutable_point() = benchmarkPoint();
  v1::PredictResponse presp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  EXPECT_TRUE(stub->Predict(&ctx, preq, &presp).ok());
}

TEST(ServiceTest, ConcurrentReloadsUnderLoadFailNoCall) {
  const fs::path dir = freshDir("reload");
  fs::copy_file(kFixtureModel, dir / "a.json");
  fs::copy_file(kFixtureModel, dir / "b.json");
  Server server(testConfig("reload-srv", (dir / "a.json").string()));
  std::atomic<bool> stop{false};
  std::atomic<int> ok{0}, failed{0};
  std::vector<std::thread> clients;
  for (int t = 0; t < 3; ++t) {
    clients.emplace_back([&, t] {
      auto stub = advisoryStub(server);
      v1::PredictRequest req;
      *req.mutable_point() = benchmarkPoint();
      req.mutable_point()->set_rotary_speed_rpm(300 + 100 * t);
      while (!stop) {
        v1::PredictResponse resp;
        grpc::ClientContext ctx;
        withDeadline(ctx);
        const grpc::Status st = stub->Predict(&ctx, req, &resp);
        (st.ok() && std::isfinite(resp.prediction().friction_torque_nm().mean()) ? ok : failed)++;
      }
    });
  }
  auto stub = advisoryStub(server);
  int reloads = 0;
  for (int i = 0; i < 20; ++i) {
    v1::ReloadModelRequest req;
    req.set_path((dir / (i % 2 ? "a.json" : "b.json")).string());
    v1::ReloadModelResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->ReloadModel(&ctx, req, &resp);
    EXPECT_TRUE(st.ok()) << st.error_message();
    reloads += st.ok();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop = true;
  for (auto& c : clients) c.join();
  EXPECT_EQ(reloads, 20);
  EXPECT_EQ(failed.load(), 0);
  EXPECT_GT(ok.load(), 100);
  EXPECT_EQ(server.models().current()->info.path, (dir / "a.json").string());
}

// 10,000+ generated bad requests across every field: each answer is a proper status naming
// the field, and the server keeps answering good requests afterwards.
TEST(ServiceTest, MalformedInputSweepGetsProperStatusesAndNeverCrashes) {
  Server server(testConfig("sweep"));
  auto stub = advisoryStub(server);
  std::mt19937_64 rng(20261212);
  const std::vector<std::pair<std::string, void (v1::OperatingPoint::*)(double)>> fields = {
      {"rotary_speed_rpm", &v1::OperatingPoint::set_rotary_speed_rpm},
      {"feed_force_N", &v1::OperatingPoint::set_feed_force_n},
      {"flow_rate_L_min", &v1::OperatingPoint::set_flow_rate_l_min},
      {"kinematic_viscosity_m2_s", &v1::OperatingPoint::set_kinematic_viscosity_m2_s},
      {"density_kg_m3", &v1::OperatingPoint::set_density_kg_m3},
      {"friction_coefficient", &v1::OperatingPoint::set_friction_coefficient},
      {"formation_modulus_Pa", &v1::OperatingPoint::set_formation_modulus_pa},
      {"pump_pressure_Pa", &v1::OperatingPoint::set_pump_pressure_pa}};
  const double badValues[] = {std::numeric_limits<double>::quiet_NaN(),
                              -std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::infinity(),
                              -std::numeric_limits<double>::infinity(),
                              -1.0,
                              -1e-300,
                              -1e300,
                              1e300,
                              1e20,
                              std::numeric_limits<double>::denorm_min() * -1};
  int unary = 0, wrongCode = 0, unnamed = 0;
  for (int i = 0; i < 10000; ++i) {
    v1::PredictRequest req;
    *req.mutable_point() = benchmarkPoint();
    // One to three bad fields per request.
    std::vector<std::string> expected;
    const int nBad = 1 + static_cast<int>(rng() % 3);
    for (int k = 0; k < nBad; ++k) {
      const auto& [name, setter] = fields[rng() % fields.size()];
      double v = badValues[rng() % std::size(badValues)];
      (req.mutable_point()->*setter)(v);
      expected.push_back("point." + name);
    }
    v1::PredictResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    const grpc::Status st = stub->Predict(&ctx, req, &resp);
    ++unary;
    if (st.error_code() != grpc::StatusCode::INVALID_ARGUMENT) {
      ++wrongCode;
      continue;
    }
    const auto named = violatedFields(st);
    for (const auto& e : expected)
      if (!contains(named, e)) ++unnamed;
  }
  EXPECT_EQ(unary, 10000);
  EXPECT_EQ(wrongCode, 0);
  EXPECT_EQ(unnamed, 0);

  // Raw bytes that are not a PredictRequest (or are one by accident): a status, never a crash.
  grpc::GenericStub generic(
      grpc::CreateChannel(server.grpcTarget(), grpc::InsecureChannelCredentials()));
  auto genericCall = [&](const std::string& bytes) {
    grpc::Slice slice(bytes);
    grpc::ByteBuffer in(&slice, 1), out;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    grpc::Status st;
    bool done = false;
    std::mutex mu;
    std::condition_variable cv;
    generic.UnaryCall(&ctx, "/annulus.v1.AdvisoryService/Predict", grpc::StubOptions(), &in, &out,
                      [&](grpc::Status s) {
                        std::lock_guard lock(mu);
                        st = s;
                        done = true;
                        cv.notify_one();
                      });
    std::unique_lock lock(mu);
    cv.wait(lock, [&] { return done; });
    return st;
  };
  {
    // The raw path itself works: a well-formed request answers OK.
    v1::PredictRequest good;
    *good.mutable_point() = benchmarkPoint();
    EXPECT_TRUE(genericCall(good.SerializeAsString()).ok());
  }
  int garbage = 0, improper = 0;
  for (int i = 0; i < 500; ++i) {
    std::string bytes(1 + rng() % 64, '\0');
    for (char& c : bytes) c = static_cast<char>(rng() & 0xff);
    const grpc::Status st = genericCall(bytes);
    ++garbage;
    const auto code = st.error_code();
    // INTERNAL / UNIMPLEMENTED: gRPC's own answer to a body that does not parse (sync and callback
    // API differ); INVALID_ARGUMENT: it parsed and validation refused it; OK: it parsed into a
    // valid request by chance.
    if (code != grpc::StatusCode::INVALID_ARGUMENT && code != grpc::StatusCode::INTERNAL &&
        code != grpc::StatusCode::OK && code != grpc::StatusCode::UNIMPLEMENTED) {
      if (improper == 0) ADD_FAILURE() << "improper status " << code << " " << st.error_message();
      ++improper;
    }
  }
  EXPECT_EQ(garbage, 500);
  EXPECT_EQ(improper, 0);

  // Still healthy and answering.
  v1::PredictRequest good;
  *good.mutable_point() = benchmarkPoint();
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  EXPECT_TRUE(stub->Predict(&ctx, good, &resp).ok());
}

TEST(ServiceTest, ExpiredDeadlinesAndOversizedMessagesAreRefusedCleanly) {
  ServerConfig c = testConfig("limits");
  c.maxMessageBytes = 64 * 1024;
  Server server(c);
  auto stub = advisoryStub(server);
  v1::PredictRequest req;
  *req.mutable_point() = benchmarkPoint();
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() - std::chrono::seconds(1));
  EXPECT_EQ(stub->Predict(&ctx, req, &resp).error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);

  v1::RecommendRequest big;
  *big.mutable_point() = benchmarkPoint();
  for (int i = 0; i < 5000; ++i) big.add_controllable()->set_setpoint(std::string(20, 'x'));
  ASSERT_GT(big.ByteSizeLong(), 64u * 1024u);
  v1::RecommendResponse rresp;
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  EXPECT_EQ(stub->Recommend(&ctx2, big, &rresp).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
}

TEST(ServiceTest, EstimateFrictionRecoversTheCoefficientThePredictionWasMadeWith) {
  Server server(testConfig("friction"));
  auto stub = advisoryStub(server);
  // Round trip through the same model: torque predicted at mu = 0.3, then inverted.
  v1::PredictRequest preq;
  *preq.mutable_point() = benchmarkPoint();
  preq.mutable_point()->set_friction_coefficient(0.3);
  v1::PredictResponse presp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  ASSERT_TRUE(stub->Predict(&ctx, preq, &presp).ok());
  v1::EstimateFrictionRequest req;
  *req.mutable_point() = benchmarkPoint();
  req.set_measured_torque_nm(presp.prediction().friction_torque_nm().mean());
  v1::EstimateFrictionResponse resp;
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  const grpc::Status st = stub->EstimateFriction(&ctx2, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  constexpr double kTolerance = 1e-3;  // bisection on a smooth monotone surrogate
  EXPECT_NEAR(resp.friction_coefficient().mean(), 0.3, kTolerance);
  EXPECT_GT(resp.friction_coefficient().std(), 0.0);
  EXPECT_NEAR(resp.at_estimate().friction_torque_nm().mean(), req.measured_torque_nm(),
              1e-2 * req.measured_torque_nm());
  req.set_measured_torque_nm(-1);
  grpc::ClientContext ctx3;
  withDeadline(ctx3);
  const grpc::Status bad = stub->EstimateFriction(&ctx3, req, &resp);
  EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(bad), "measured_torque_Nm"));
}

TEST(ServiceTest, RecommendAnswersFromTheAdvisoryEngineAndValidatesItsBounds) {
  Server server(testConfig("recommend"));
  auto stub = advisoryStub(server);
  v1::RecommendRequest req;
  *req.mutable_point() = benchmarkPoint();
  v1::RecommendResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  const grpc::Status st = stub->Recommend(&ctx, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_TRUE(std::isfinite(resp.current().friction_torque_nm().mean()));
  // The study's strategies at the benchmark point: flow 50 L/min and nu 1e-6 outside their windows,
  // mu 0.3621 > 0.15, formation 52 GPa > 20 GPa.
  std::vector<std::string> ids;
  for (const auto& a : resp.strategies()) ids.push_back(a.id());
  std::sort(ids.begin(), ids.end());
  EXPECT_EQ(ids, (std::vector<std::string>{"flow-rate-window", "hard-formation",
                                           "high-friction-drag-reducer", "viscosity-window"}));
  for (const auto& r : resp.recommendations()) {
    EXPECT_FALSE(r.setpoint().empty());
    EXPECT_TRUE(std::isfinite(r.recommended_value()));
    EXPECT_FALSE(r.reason().empty());
  }
  v1::RecommendRequest bad = req;
  auto* b = bad.add_controllable();
  b->set_setpoint("hookload");
  auto* b2 = bad.add_controllable();
  b2->set_setpoint("rotary_speed_rpm");
  b2->set_min(500);
  b2->set_max(100);
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  const grpc::Status st2 = stub->Recommend(&ctx2, bad, &resp);
  EXPECT_EQ(st2.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st2), "controllable[0].setpoint"));
  EXPECT_TRUE(contains(violatedFields(st2), "controllable[1]"));
}

TEST(ServiceTest, StreamAdvisoriesConvertsFieldUnitsAndHonoursTheInterval) {
  Server server(testConfig("stream"));
  auto stub = advisoryStub(server);
  grpc::ClientContext ctx;
  withDeadline(ctx, 10);
  auto stream = stub->StreamAdvisories(&ctx);
  v1::StreamAdvisoriesRequest cfg;
  cfg.mutable_config()->set_interval_s(0.25);
  ASSERT_TRUE(stream->Write(cfg));
  // 10 frames 100 ms apart: advisories at t = 0, 300, 600, 900 ms (interval 250 ms).
  std::vector<v1::Advisory> got;
  for (int i = 0; i < 10; ++i) {
    v1::StreamAdvisoriesRequest f;
    f.mutable_frame()->set_time_unix_ms(1'700'000'000'000 + 100 * i);
    auto add = [&](const char* m, double v, const char* u) {
      auto* c = f.mutable_frame()->add_channels();
      c->set_mnemonic(m);
      c->set_value(v);
      c->set_unit(u);
    };
    add("RPMA", 500, "rpm");
    add("WOBA", 2.0, "klbf");
    add("MFIA", 13.2, "galUS/min");
    add("MDIA", 9.0, "lbm/galUS");
    add("TQA", 1.5, "kN.m");
    add("DBTM", 1200, "m");
    ASSERT_TRUE(stream->Write(f));
  }
  stream->WritesDone();
  v1::Advisory a;
  while (stream->Read(&a)) got.push_back(a);
  const grpc::Status st = stream->Finish();
  ASSERT_TRUE(st.ok()) << st.error_message();
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[1].frame_time_unix_ms() - got[0].frame_time_unix_ms(), 300);
  EXPECT_EQ(got[3].frames_received(), 10u);
  const v1::OperatingPoint& p = got[0].point();
  EXPECT_NEAR(p.rotary_speed_rpm(), 500.0, 1e-9);
  EXPECT_NEAR(p.feed_force_n(), annulus::units::toSI(2.0, "klbf", annulus::units::Quantity::Force),
              1e-9);
  EXPECT_NEAR(p.flow_rate_l_min(),
              6e4 * annulus::units::toSI(13.2, "galUS/min", annulus::units::Quantity::FlowRate),
              1e-9);
  EXPECT_NEAR(p.density_kg_m3(),
              annulus::units::toSI(9.0, "lbm/galUS", annulus::units::Quantity::Density), 1e-9);
  EXPECT_TRUE(std::isfinite(got[0].prediction().friction_torque_nm().mean()));
  bool torqueNote = false;
  for (const auto& n : got[0].notes()) torqueNote |= n.find("TQA") != std::string::npos;
  EXPECT_TRUE(torqueNote);
}

// Torques generated by the model at mu = 0.20 (ten frames) then 0.32 (ten frames): the stream's
// estimates recover 0.20 within 5 %, the baseline settles on it, and the trend raises a
// "rising" alert once the smoothed coefficient is more than the threshold above it.
TEST(ServiceTest, StreamAdvisoriesTracksTheFrictionTrendAndAlertsOnDrift) {
  Server server(testConfig("stream-trend"));
  auto stub = advisoryStub(server);
  auto torqueAt = [&](double mu) {
    v1::PredictRequest req;
    *req.mutable_point() = benchmarkPoint();
    req.mutable_point()->set_friction_coefficient(mu);
    v1::PredictResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    EXPECT_TRUE(stub->Predict(&ctx, req, &resp).ok());
    return resp.prediction().friction_torque_nm().mean();
  };
  const double seal_Nm = 40.0;
  const double lowTorque = torqueAt(0.20) + seal_Nm, highTorque = torqueAt(0.32) + seal_Nm;
  ASSERT_GT(highTorque, lowTorque);

  grpc::ClientContext ctx;
  withDeadline(ctx, 20);
  auto stream = stub->StreamAdvisories(&ctx);
  v1::StreamAdvisoriesRequest cfg;
  cfg.mutable_config()->set_interval_s(0);
  *cfg.mutable_config()->mutable_base_point() = benchmarkPoint();
  cfg.mutable_config()->set_seal_torque_nm(seal_Nm);
  cfg.mutable_config()->set_friction_baseline_frames(10);
  cfg.mutable_config()->set_friction_drift_threshold(0.05);
  cfg.mutable_config()->set_friction_window_frames(1);  // one estimate per frame
  ASSERT_TRUE(stream->Write(cfg));
  for (int i = 0; i < 20; ++i) {
    v1::StreamAdvisoriesRequest f;
    f.mutable_frame()->set_time_unix_ms(1'700'000'000'000 + 1000 * i);
    auto* c = f.mutable_frame()->add_channels();
    c->set_mnemonic("TQA");
    c->set_value((i < 10 ? lowTorque : highTorque) / 1000.0);
    c->set_unit("kN.m");
    ASSERT_TRUE(stream->Write(f));
  }
  stream->WritesDone();
  std::vector<v1::Advisory> got;
  v1::Advisory a;
  while (stream->Read(&a)) got.push_back(a);
  const grpc::Status st = stream->Finish();
  ASSERT_TRUE(st.ok()) << st.error_message();
  ASSERT_EQ(got.size(), 20u);
  for (int i = 0; i < 10; ++i) {
    const auto& t = got[i].friction_trend();
    EXPECT_NEAR(t.latest().mean(), 0.20, 0.05 * 0.20) << "frame " << i;
    EXPECT_GT(t.latest().std(), 0.0);
    EXPECT_EQ(t.has_baseline(), i >= 9) << "frame " << i;
    EXPECT_FALSE(t.alert()) << "frame " << i;
    EXPECT_EQ(t.estimates(), static_cast<std::uint64_t>(i + 1));
  }
  EXPECT_NEAR(got[9].friction_trend().baseline(), 0.20, 0.01);
  const auto& last = got.back().friction_trend();
  EXPECT_NEAR(last.latest().mean(), 0.32, 0.05 * 0.32);
  EXPECT_TRUE(last.alert());
  EXPECT_GT(last.drift(), 0.05);
  EXPECT_NE(last.message().find("rising"), std::string::npos) << last.message();
  bool noted = false;
  for (const auto& n : got.back().notes()) noted |= n.find("rising") != std::string::npos;
  EXPECT_TRUE(noted);
  // The first high-torque frame moves the EWMA by 0.2 * 0.12 = 0.024 < 0.05: no alert yet.
  EXPECT_FALSE(got[10].friction_trend().alert());

  // The live panels' series: the last frame's measured torque and friction estimate.
  const std::string text = httpGet(server.metricsPort(), "/metrics");
  const auto gauge = [&](const std::string& series) {
    const auto at = text.find(series + " ");
    return at == std::string::npos ? -1.0 : std::stod(text.substr(at + series.size() + 1));
  };
  EXPECT_NEAR(gauge("annulus_stream_torque_newton_metres{quantity=\"measured\"}"), highTorque,
              1e-9 * highTorque);
  EXPECT_NEAR(gauge("annulus_stream_friction_coefficient{quantity=\"estimate\"}"),
              last.latest().mean(), 1e-12);
  EXPECT_GT(gauge("annulus_stream_torque_newton_metres{quantity=\"predicted_sd\"}"), 0.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string dash = httpGet(server.metricsPort(), "/api/dashboard");
  for (const char* key : {"\"stream_measured_torque_Nm\":[", "\"friction_estimate\":[",
                          "\"channel_issues_per_s\":[", "\"rig_states\":"})
    EXPECT_NE(dash.find(key), std::string::npos) << key;

  // A bad trend setting is named.
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  auto bad = stub->StreamAdvisories(&ctx2);
  v1::StreamAdvisoriesRequest badCfg;
  badCfg.mutable_config()->set_friction_smoothing(3.0);
  bad->Write(badCfg);
  bad->WritesDone();
  while (bad->Read(&a)) {
  }
  const grpc::Status bst = bad->Finish();
  EXPECT_EQ(bst.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(bst), "config.friction_smoothing")) << bst.error_message();
}

// A rejected value never ends a stream: each bad channel is listed with its reason, the frame
// is answered with the last good (or base) value, and the stream goes on.
TEST(ServiceTest, StreamAdvisoriesListsRejectedChannelsAndKeepsStreaming) {
  Server server(testConfig("stream-bad"));
  auto stub = advisoryStub(server);
  const std::vector<std::tuple<std::string, double, std::string, std::string>> cases = {
      {"XYZQ", 1.0, "rpm", "unknown_mnemonic"},
      {"WOBA", 1.0, "furlong", "unknown_unit"},
      {"WOBA", 1.0, "rpm", "unknown_unit"},
      {"WOBA", std::numeric_limits<double>::quiet_NaN(), "kN", "null"},
      {"WOBA", -999.25, "kN", "null"},
      {"HKLA", 50.0, "t", ""},  // a mass unit on a force channel: weight, no issue
      {"RPMA", -60.0, "rpm", "implausible"},
      {"RPMA", 1e6, "rpm", "implausible"},
      {"MDIA", 5.56, "g/cm3", "implausible"},
      {"PV", 1e-300, "cP", "implausible"},
      {"MFIA", 60.0, "L/min", "duplicate"}};
  grpc::ClientContext ctx;
  withDeadline(ctx, 10);
  auto stream = stub->StreamAdvisories(&ctx);
  v1::StreamAdvisoriesRequest cfg;
  cfg.mutable_config()->mutable_base_point()->set_rotary_speed_rpm(300);
  ASSERT_TRUE(stream->Write(cfg));
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const auto& [m, v, u, reason] = cases[k];
    v1::StreamAdvisoriesRequest f;
    f.mutable_frame()->set_time_unix_ms(1'700'000'000'000 + 1000 * static_cast<std::int64_t>(k));
    auto* c0 = f.mutable_frame()->add_channels();
    c0->set_mnemonic("MFIA");
    c0->set_value(50);
    c0->set_unit("L/min");
    auto* c1 = f.mutable_frame()->add_channels();
    c1->set_mnemonic(m);
    c1->set_value(v);
    c1->set_unit(u);
    ASSERT_TRUE(stream->Write(f));
    v1::Advisory a;
    ASSERT_TRUE(stream->Read(&a)) << m << " " << u;
    EXPECT_TRUE(a.has_prediction()) << a.prediction_error();
    EXPECT_NEAR(a.point().rotary_speed_rpm(), 300.0, 1e-9) << m;  // base point, never the glitch
    EXPECT_NEAR(a.point().flow_rate_l_min(), 50.0, 1e-9) << m;
    EXPECT_FALSE(a.rig_state().empty());
    if (reason.empty()) {
      EXPECT_EQ(a.channel_issues_size(), 0) << m;
      continue;
    }
    ASSERT_EQ(a.channel_issues_size(), 1) << m << " " << u;
    EXPECT_EQ(a.channel_issues(0).mnemonic(), m);
    EXPECT_EQ(a.channel_issues(0).reason(), reason) << a.channel_issues(0).detail();
    EXPECT_EQ(a.channel_issues(0).has_value(), std::isfinite(v));
  }
  // 50,000 unknown mnemonics in one frame: a bounded list and a count of the rest.
  v1::StreamAdvisoriesRequest big;
  big.mutable_frame()->set_time_unix_ms(1'700'000'100'000);
  for (int i = 0; i < 50'000; ++i) {
    auto* c = big.mutable_frame()->add_channels();
    std::string name = "Q";
    name += std::to_string(i);
    c->set_mnemonic(name);  // no value or unit: the frame stays under the 1 MiB message limit
  }
  ASSERT_TRUE(stream->Write(big));
  v1::Advisory a;
  ASSERT_TRUE(stream->Read(&a));
  EXPECT_EQ(a.channel_issues_size(), 20);
  // 50,000 unknown mnemonics, and MFIA and HKLA now stale (90 s past their last good value).
  EXPECT_EQ(a.channel_issues_omitted(), 49'982u);
  EXPECT_LT(a.ByteSizeLong(), 16'384u);
  stream->WritesDone();
  while (stream->Read(&a)) {
  }
  const grpc::Status st = stream->Finish();
  EXPECT_TRUE(st.ok()) << st.error_message();
  // The issues by bounded labels (unknown names under "other"), and frames by source.
  const std::string metrics = httpGet(server.metricsPort(), "/metrics");
  for (const char* series :
       {"annulus_channel_issues_total{mnemonic=\"RPMA\",reason=\"implausible\"} 2",
        "annulus_channel_issues_total{mnemonic=\"other\",reason=\"unknown_mnemonic\"} 21",
        "annulus_telemetry_frames_total{source=\"grpc\"} 12",
        "annulus_rig_state{state=\"IDLE\"} 0"})
    EXPECT_NE(metrics.find(series), std::string::npos) << series;
  EXPECT_EQ(metrics.find("mnemonic=\"Q1"), std::string::npos);

  // Only a malformed StreamConfig ends a stream, naming the field.
  grpc::ClientContext ctx2;
  withDeadline(ctx2);
  auto bad = stub->StreamAdvisories(&ctx2);
  v1::StreamAdvisoriesRequest badCfg;
  badCfg.mutable_config()->set_telemetry_yaml("ranges: {MDIA: {min: 3, max: 1, unit: g/cm3}}");
  bad->Write(badCfg);
  bad->WritesDone();
  while (bad->Read(&a)) {
  }
  const grpc::Status bst = bad->Finish();
  EXPECT_EQ(bst.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(bst.error_message().find("config.telemetry_yaml: ranges.MDIA"), std::string::npos)
      << bst.error_message();
}

TEST(ServiceTest, MetricsEndpointExposesTheContractNamesAndPassesPromtool) {
  Server server(testConfig("metrics"));
  auto stub = advisoryStub(server);
  for (int i = 0; i < 20; ++i) {
    v1::PredictRequest req;
    *req.mutable_point() = benchmarkPoint();
    if (i % 5 == 0) req.mutable_point()->set_density_kg_m3(-1);
    v1::PredictResponse resp;
    grpc::ClientContext ctx;
    withDeadline(ctx);
    (void)stub->Predict(&ctx, req, &resp);
  }
  const std::string text = httpGet(server.metricsPort(), "/metrics");
  for (const char* name :
       {"grpc_server_started_total", "grpc_server_handled_total",
        "grpc_server_handling_seconds_bucket", "annulus_predict_duration_seconds_bucket",
        "annulus_predictions_total", "annulus_out_of_envelope_total",
        "annulus_resonance_risk_total{level=\"high\"}", "annulus_recomputations{state=\"queued\"}",
        "annulus_recomputation_duration_seconds", "annulus_model_info{model="})
    EXPECT_NE(text.find(name), std::string::npos) << name;
  EXPECT_NE(text.find("grpc_code=\"InvalidArgument\""), std::string::npos);
  EXPECT_NE(text.find("annulus_predictions_total 16"), std::string::npos);

  const fs::path f = freshDir("promtool") / "metrics.txt";
  std::ofstream(f) << text;
  int rc = 0;
  const std::string out = runCapture("promtool check metrics < " + f.string() + " 2>&1", &rc);
  EXPECT_EQ(rc, 0) << "promtool (Debian package prometheus) says: " << out;

  // Dashboard page and its data.
  EXPECT_NE(httpGet(server.metricsPort(), "/").find("<canvas"), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_NE(httpGet(server.metricsPort(), "/api/dashboard").find("\"requests_per_s\":["),
            std::string::npos);
}

TEST(ServiceTest, ServeCommandStartsAndDrainsOnSigterm) {
  const fs::path dir = freshDir("serve-cli");
  const fs::path ready = dir / "ready.json";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string dataDir = (dir / "var").string();
    execl(ANNULUS_CLI, ANNULUS_CLI, "serve", "--model", kFixtureModel.c_str(), "--listen",
          "127.0.0.1:0", "--metrics", "127.0.0.1:0", "--data-dir", dataDir.c_str(), "--ready-file",
          ready.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  for (int i = 0; i < 200 && !fs::exists(ready); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_TRUE(fs::exists(ready));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::string readyText;
  {
    std::ifstream in(ready);
    std::getline(in, readyText);
  }
  const auto portPos = readyText.find("\"grpc_port\":");
  ASSERT_NE(portPos, std::string::npos) << readyText;
  const int port = std::stoi(readyText.substr(portPos + 12));
  auto stub = v1::AdvisoryService::NewStub(
      grpc::CreateChannel("127.0.0.1:" + std::to_string(port), grpc::InsecureChannelCredentials()));
  v1::PredictRequest req;
  *req.mutable_point() = benchmarkPoint();
  v1::PredictResponse resp;
  grpc::ClientContext ctx;
  withDeadline(ctx);
  EXPECT_TRUE(stub->Predict(&ctx, req, &resp).ok());
  const auto t0 = std::chrono::steady_clock::now();
  kill(pid, SIGTERM);
  int status = 0;
  pid_t r = 0;
  for (int i = 0; i < 200 && (r = waitpid(pid, &status, WNOHANG)) == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (r == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "annulus serve did not exit within 10 s of SIGTERM";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  // Nothing was in flight, so the drain must not sit out its 5 s limit.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 3.0);
}
