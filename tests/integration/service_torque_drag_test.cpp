// AdvisoryService.TorqueDrag over gRPC against an in-process server: the figures are the engine's
// (annulus/well) bit for bit, the served model gives the slim-hole section where it matches, and
// bad requests are INVALID_ARGUMENT naming the field.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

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

namespace {

const std::string kSource = ANNULUS_SOURCE_DIR;
const std::string kJWell = kSource + "/models/wells/j-well.yaml";

using annulus::test::contains;
using annulus::test::readFile;
using annulus::test::violatedFields;

ServerConfig config(const std::string& name, const std::string& model) {
  ServerConfig c = annulus::test::testServerConfig(
      annulus::test::freshDir("annulus-tdrpc", name).string(), model);
  c.rulesPath.clear();  // the torque-drag call reads no rules
  return c;
}

grpc::Status call(const Server& s, const v1::TorqueDragRequest& req, v1::TorqueDragResponse* resp) {
  auto stub = v1::AdvisoryService::NewStub(annulus::test::channelTo(s));
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
  return stub->TorqueDrag(&ctx, req, resp);
}

}  // namespace

TEST(ServiceTorqueDrag, JWellEqualsTheEngineCall) {
  Server server(config("jwell", kSource + "/tests/fixtures/analytic-model.json"));
  v1::TorqueDragRequest req;
  req.set_well_yaml(readFile(kJWell));
  req.set_include_profiles(true);
  v1::TorqueDragResponse resp;
  const grpc::Status st = call(server, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();

  // The service is a thin adapter: the engine's figures, bit for bit (the fixture model's
  // geometry does not match the J-well, so the whole string is soft-string).
  const annulus::well::Well w = annulus::well::loadWellFile(kJWell);
  const annulus::well::TorqueDragReport rep = annulus::well::analyse(w);
  EXPECT_EQ(resp.well_name(), w.name);
  EXPECT_EQ(resp.bit_depth_m(), rep.bitDepth_m);
  ASSERT_EQ(resp.operations_size(), static_cast<int>(rep.operations.size()));
  for (std::size_t i = 0; i < rep.operations.size(); ++i) {
    const v1::TorqueDragOperation& op = resp.operations(static_cast<int>(i));
    EXPECT_EQ(op.operation(), annulus::well::toString(rep.operations[i].kind));
    EXPECT_EQ(op.hookload_n(), rep.operations[i].hookload_N) << op.operation();
    EXPECT_EQ(op.surface_torque_nm(), rep.operations[i].surfaceTorque_Nm) << op.operation();
    EXPECT_FALSE(op.has_section());
    ASSERT_GT(op.profile_size(), 10);
    EXPECT_EQ(op.profile(0).md_m(), 0.0);
    EXPECT_EQ(op.profile(op.profile_size() - 1).md_m(), rep.operations[i].stations.back().md_m);
    EXPECT_EQ(op.profile(0).tension_n(), rep.operations[i].stations.front().tension_N);
  }
  EXPECT_NE(resp.section_note(), "");

  // One operation at another bit depth, without profiles.
  req.set_operation("pick_up");
  req.set_bit_depth_m(1500.0);
  req.set_include_profiles(false);
  resp.Clear();
  ASSERT_TRUE(call(server, req, &resp).ok());
  annulus::well::Well shallower = w;
  shallower.bitDepth_m = 1500.0;
  const auto rep2 = annulus::well::analyse(shallower);
  ASSERT_EQ(resp.operations_size(), 1);
  EXPECT_EQ(resp.operations(0).operation(), "pick_up");
  EXPECT_EQ(resp.operations(0).hookload_n(), rep2.operations[0].hookload_N);
  EXPECT_EQ(resp.operations(0).profile_size(), 0);
  EXPECT_NE(resp.operations(0).hookload_n(), rep.operations[0].hookload_N);
}

TEST(ServiceTorqueDrag, ServedModelGivesTheSlimHoleSection) {
  Server server(config("slim", kSource + "/models/slimhole-76mm/model.json"));
  v1::TorqueDragRequest req;
  req.set_well_yaml(readFile(kSource + "/models/wells/slimhole-horizontal.yaml"));
  req.set_operation("rotating_off_bottom");
  v1::TorqueDragResponse resp;
  const grpc::Status st = call(server, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  ASSERT_EQ(resp.operations_size(), 1);
  const v1::TorqueDragOperation& op = resp.operations(0);
  ASSERT_TRUE(op.has_section()) << resp.section_note();
  EXPECT_DOUBLE_EQ(op.section().top_md_m(), 750.0);
  EXPECT_GT(op.section().friction_torque_nm().std(), 0.0);
  EXPECT_NEAR(op.section().soft_string_torque_nm() + op.section().friction_torque_nm().mean(),
              op.surface_torque_nm(), 1e-9);
}

TEST(ServiceTorqueDrag, BadRequestsAreInvalidArgumentNamingTheField) {
  Server server(config("bad", ""));
  v1::TorqueDragRequest req;
  std::string well = readFile(kJWell);
  well.replace(well.find("[1600, 60, 45]"), 14, "[900, 60, 45]");
  req.set_well_yaml(well);
  v1::TorqueDragResponse resp;
  grpc::Status st = call(server, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st), "well_yaml.well.survey_md_inc_azi[2].md_m"))
      << st.error_message();

  req.set_well_yaml(readFile(kJWell));
  req.set_operation("backreaming");
  st = call(server, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st), "operation")) << st.error_message();

  req.set_operation("");
  req.set_bit_depth_m(1e6);
  st = call(server, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st), "bit_depth_m")) << st.error_message();

  req.set_bit_depth_m(0.0);
  req.set_well_yaml(std::string((512u << 10) + 1, '#'));
  st = call(server, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st), "well_yaml")) << st.error_message();

  req.set_well_yaml("");
  st = call(server, req, &resp);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(contains(violatedFields(st), "well_yaml")) << st.error_message();

  // Without a model the whole string is soft-string, and the answer says so.
  req.set_well_yaml(readFile(kJWell));
  resp.Clear();
  st = call(server, req, &resp);
  ASSERT_TRUE(st.ok()) << st.error_message();
  EXPECT_NE(resp.section_note().find("no model"), std::string::npos) << resp.section_note();
}
