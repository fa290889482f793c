// StreamAdvisories and EstimateFriction with a well (docs/torque-drag.md sec. 12) against an
// in-process server: frames whose TQA is the j-well's soft-string torque at a known open-hole
// friction are estimated back from StreamConfig.well_yaml and from the server's `well:`; the
// dashboard's /api/well serves the broomstick with the measured points; a bad well_yaml is
// INVALID_ARGUMENT naming config.well_yaml.<key path> and the server goes on answering.
#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "annulus/telemetry/pipeline.hpp"
#include "annulus/v1/advisory.grpc.pb.h"
#include "annulus/well/torque_drag.hpp"
#include "annulus/well/well.hpp"
#include "google/rpc/error_details.pb.h"
#include "google/rpc/status.pb.h"
#include "server/server.hpp"
#include "support/test_server.hpp"

namespace fs = std::filesystem;
namespace v1 = annulus::v1;
using annulus::server::Server;
using annulus::server::ServerConfig;
using namespace annulus::well;

namespace {

const std::string kSource = ANNULUS_SOURCE_DIR;
const std::string kJWell = kSource + "/models/wells/j-well.yaml";
const std::string kModel = kSource + "/models/slimhole-76mm/model.json";

ServerConfig config(const std::string& name, const std::string& well = "") {
  const fs::path d =
      fs::temp_directory_path() / ("annulus-wellrpc-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  ServerConfig c;
  c.listenAddress = "127.0.0.1:0";
  c.metricsAddress = "127.0.0.1:0";
  c.modelPath = kModel;
  c.dataDir = d.string();
  c.auth = annulus::server::AuthMode::None;
  c.wellPath = well;
  return c;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using annulus::test::httpGet;

// The j-well's rotating off-bottom surface torque at bit depth d, open-hole friction mu.
double jWellTorque(double d, double mu) {
  const Well w = loadWellFile(kJWell);
  Operation op;
  op.kind = OperationKind::RotatingOffBottom;
  op.casedFriction = 0.20;
  op.openFriction = mu;
  return solve(buildGrid(w, Trajectory(w.survey), d), op, false).surfaceTorque_Nm;
}

v1::StreamAdvisoriesRequest frame(std::int64_t t_ms, double torque_Nm) {
  v1::StreamAdvisoriesRequest f;
  f.mutable_frame()->set_time_unix_ms(1'700'000'000'000 + t_ms);
  auto add = [&](const char* m, double v, const char* u) {
    auto* c = f.mutable_frame()->add_channels();
    c->set_mnemonic(m);
    c->set_value(v);
    c->set_unit(u);
  };
  add("RPMA", 80, "rpm");
  add("TQA", torque_Nm / 1e3, "kN.m");
  add("WOBA", 0, "kN");
  add("MFIA", 50, "L/min");
  add("DBTM", 2500, "m");
  add("DMEA", 2600, "m");
  add("HKLA", 1000, "kN");
  return f;
}

struct StreamResult {
  grpc::Status status;
  std::vector<v1::Advisory> advisories;
};

StreamResult stream(const Server& s, const v1::StreamConfig& cfg, double torque_Nm, int frames) {
  auto stub = v1::AdvisoryService::NewStub(
      grpc::CreateChannel(s.grpcTarget(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  auto st = stub->StreamAdvisories(&ctx);
  v1::StreamAdvisoriesRequest c;
  *c.mutable_config() = cfg;
  StreamResult r;
  if (st->Write(c))
    for (int i = 0; i < frames; ++i) {
      v1::Advisory a;
      if (!st->Write(frame(1000 * i, torque_Nm)) || !st->Read(&a)) break;
      r.advisories.push_back(a);
    }
  st->WritesDone();
  v1::Advisory a;
  while (st->Read(&a)) r.advisories.push_back(a);
  r.status = st->Finish();
  return r;
}

std::vector<std::string> violatedFields(const grpc::Status& s) {
  std::vector<std::string> fields;
  google::rpc::Status details;
  if (!details.ParseFromString(s.error_details())) return fields;
  for (const auto& any : details.details()) {
    google::rpc::BadRequest br;
    if (any.UnpackTo(&br))
      for (const auto& v : br.field_violations()) fields.push_back(v.field());
  }
  return fields;
}

}  // namespace

TEST(ServiceWell, StreamWithWellYamlEstimatesTheWellsFrictionAndFeedsTheBroomstick) {
  Server server(config("stream"));
  v1::StreamConfig cfg;
  cfg.set_well_yaml(readFile(kJWell));
  const double torque = jWellTorque(2500, 0.35);
  const StreamResult r = stream(server, cfg, torque, 12);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  ASSERT_EQ(r.advisories.size(), 12u);
  const v1::Advisory& a = r.advisories[9];  // the window's tenth frame: the estimate
  EXPECT_EQ(a.well_name(), "j-well");
  EXPECT_EQ(a.rig_state(), "ROTATING_OFF_BOTTOM");
  EXPECT_TRUE(a.friction_skipped_reason().empty()) << a.friction_skipped_reason();
  EXPECT_NEAR(a.friction_trend().latest().mean(), 0.35, 1e-3);
  EXPECT_GT(a.friction_trend().latest().std(), 0.0);
  EXPECT_EQ(a.friction_trend().latest_operation(), "rotating_off_bottom");
  EXPECT_EQ(a.friction_trend().latest_hole(), "open");
  EXPECT_NEAR(a.friction_trend().latest_bit_depth_m(), 2500.0, 1e-9);
  ASSERT_TRUE(a.has_well());
  EXPECT_EQ(a.well().operation(), "rotating_off_bottom");
  EXPECT_NEAR(a.well().expected_surface_torque_nm(), jWellTorque(2500, 0.30), 1e-6 * torque);
  EXPECT_NEAR(a.well().measured(), torque, 1e-6 * torque);
  for (const std::string& n : a.notes())
    EXPECT_EQ(n.find("no well configured"), std::string::npos) << n;

  // The dashboard's broomstick: the j-well, four friction lines, the stream's measured points.
  const nlohmann::json j = nlohmann::json::parse(httpGet(server.metricsPort(), "/api/well"));
  EXPECT_EQ(j["well"], "j-well");
  ASSERT_EQ(j["frictions"].size(), 4u);
  ASSERT_EQ(j["bit_depth_m"].size(), 25u);
  EXPECT_NEAR(j["bit_depth_m"].back().get<double>(), 3000.0, 1e-9);
  // Pick-up hookload grows with friction at the bottom depth.
  EXPECT_GT(j["pick_up_hookload_N"][3].back().get<double>(),
            j["pick_up_hookload_N"][0].back().get<double>());
  ASSERT_EQ(j["measured"].size(), 12u);
  EXPECT_EQ(j["measured"][0]["operation"], "rotating_off_bottom");
  EXPECT_NEAR(j["measured"][0]["value"].get<double>(), torque, 1e-6 * torque);
  EXPECT_NE(httpGet(server.metricsPort(), "/").find("/api/well"), std::string::npos);
}

TEST(ServiceWell, WithoutAWellTheAdvisorySaysSoAndTheBoardIsEmpty) {
  Server server(config("nowell"));
  const StreamResult r = stream(server, v1::StreamConfig{}, 10.0, 3);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  ASSERT_EQ(r.advisories.size(), 3u);
  EXPECT_TRUE(r.advisories[0].well_name().empty());
  EXPECT_FALSE(r.advisories[0].has_well());
  const auto& notes = r.advisories[0].notes();
  EXPECT_NE(std::find(notes.begin(), notes.end(), annulus::telemetry::kNoWellNote), notes.end());
  EXPECT_EQ(nlohmann::json::parse(httpGet(server.metricsPort(), "/api/well"))["well"], nullptr);
}

TEST(ServiceWell, ABadWellYamlIsInvalidArgumentNamingTheEntryAndTheServerGoesOn) {
  Server server(config("bad"));
  std::string well = readFile(kJWell);
  well.replace(well.find("[1600, 60, 45]"), 14, "[900, 60, 45]");
  v1::StreamConfig cfg;
  cfg.set_well_yaml(well);
  const StreamResult bad = stream(server, cfg, 1000.0, 1);
  EXPECT_EQ(bad.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const auto fields = violatedFields(bad.status);
  EXPECT_NE(
      std::find(fields.begin(), fields.end(), "config.well_yaml.well.survey_md_inc_azi[2].md_m"),
      fields.end())
      << bad.status.error_message();
  cfg.set_well_yaml("well: [not, a, map]");
  const StreamResult bad2 = stream(server, cfg, 1000.0, 1);
  EXPECT_EQ(bad2.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const auto f2 = violatedFields(bad2.status);
  ASSERT_FALSE(f2.empty());
  EXPECT_EQ(f2.front().rfind("config.well_yaml", 0), 0u) << f2.front();
  // The next stream on the same server is answered.
  cfg.set_well_yaml(readFile(kJWell));
  const StreamResult ok = stream(server, cfg, 1000.0, 2);
  EXPECT_TRUE(ok.status.ok()) << ok.status.error_message();
  EXPECT_EQ(ok.advisories.size(), 2u);
}

TEST(ServiceWell, EstimateFrictionUsesTheServersWell) {
  Server server(config("estimate", kJWell));
  auto stub = v1::AdvisoryService::NewStub(
      grpc::CreateChannel(server.grpcTarget(), grpc::InsecureChannelCredentials()));
  v1::EstimateFrictionRequest req;
  req.mutable_point()->set_rotary_speed_rpm(80);
  req.set_measured_torque_nm(jWellTorque(2400, 0.26));
  req.set_bit_depth_m(2400);
  v1::EstimateFrictionResponse resp;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  const grpc::Status st = stub->EstimateFriction(&ctx, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_EQ(resp.well_name(), "j-well");
  EXPECT_EQ(resp.hole(), "open");
  EXPECT_NEAR(resp.friction_coefficient().mean(), 0.26, 1e-3);
  EXPECT_NEAR(resp.expected_surface_torque_nm(), jWellTorque(2400, 0.30), 1e-6);
  EXPECT_NEAR(resp.bit_depth_m(), 2400.0, 1e-9);
  // A stream without its own well_yaml uses the server's too.
  const StreamResult r = stream(server, v1::StreamConfig{}, jWellTorque(2500, 0.35), 10);
  ASSERT_TRUE(r.status.ok()) << r.status.error_message();
  ASSERT_EQ(r.advisories.size(), 10u);
  EXPECT_EQ(r.advisories[9].well_name(), "j-well");
  EXPECT_NEAR(r.advisories[9].friction_trend().latest().mean(), 0.35, 1e-3);
  // A bit depth below the hole names the field.
  req.set_bit_depth_m(5000);
  grpc::ClientContext ctx2;
  const grpc::Status bad = stub->EstimateFriction(&ctx2, req, &resp);
  EXPECT_EQ(bad.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  const auto fields = violatedFields(bad);
  EXPECT_NE(std::find(fields.begin(), fields.end(), "bit_depth_m"), fields.end());
}

TEST(ServiceWell, EstimateFrictionWithoutAWellSaysSo) {
  Server server(config("estimate-nowell"));
  auto stub = v1::AdvisoryService::NewStub(
      grpc::CreateChannel(server.grpcTarget(), grpc::InsecureChannelCredentials()));
  v1::EstimateFrictionRequest req;
  req.mutable_point()->set_rotary_speed_rpm(600);
  req.set_measured_torque_nm(10);
  v1::EstimateFrictionResponse resp;
  grpc::ClientContext ctx;
  const grpc::Status st = stub->EstimateFriction(&ctx, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_TRUE(resp.well_name().empty());
  EXPECT_EQ(resp.note().rfind("no well configured", 0), 0u) << resp.note();
}
