// Feeding recomputations back into the model (issue "Recomputation jobs"): a small
// structure-backend model, recomputations at two operating points on its geometry with the same
// physics and preset, `annulus client export-runs`, `annulus calibrate --add-runs` -> a new model
// version trained on the extra runs, served by ReloadModel. Runs of other physics or resolution are
// refused by name.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "annulus/v1/advisory.grpc.pb.h"
#include "annulus/v1/recomputation.grpc.pb.h"
#include "server/server.hpp"
#include "support/test_helpers.hpp"

namespace fs = std::filesystem;
namespace v1 = annulus::v1;
using annulus::server::Server;
using annulus::server::ServerConfig;

namespace {

using annulus::test::readFile;
using annulus::test::runShell;
fs::path freshDir(const std::string& name) {
  return annulus::test::freshDir("annulus-feedback", name);
}

// A short, coarse structure-backend calibration (the shipped model's physics, the calibration
// preset).
fs::path smallStructureCalibration(const fs::path& dir) {
  const fs::path p = dir / "calibration.yaml";
  std::ofstream(p)
      << "name: feedback-test\nversion: 0.1.0\n"
         "description: test model for the recomputation feedback loop\n"
         "scenario: "
      << ANNULUS_SOURCE_DIR
      << "/models/scenarios/paper-benchmark.yaml\n"
         "backend: structure:calibration\nresolution_preset: calibration\n"
         "design: {method: maximin_lhs, initial_runs: 8, adaptive_runs: 0, seed: 3}\n"
         "inputs:\n"
         "  rotary_speed_rpm: [300, 700]\n"
         "  feed_force_N: 10000\n"
         "  flow_rate_L_min: 50\n"
         "  kinematic_viscosity_m2_s: 1.0e-6\n"
         "  density_kg_m3: 1000\n"
         "  friction_coefficient: [0.2, 0.45]\n"
         "  formation_modulus_Pa: 52.0e9\n"
         "  pump_pressure_Pa: 0.5e6\n"
         "surrogate: {kernel: matern52, restarts: 1, max_iterations: 100, cv_folds: 4}\n"
         "resonance: {bit_blade_count: 5, separation: 0.15, rpm_range: [0, 800], modes: 6}\n"
         "modal_rom: {elements: 40, basis_modes_per_group: 6}\n";
  return p;
}

v1::OperatingPoint point(double rpm, double mu) {
  v1::OperatingPoint p;
  p.set_rotary_speed_rpm(rpm);
  p.set_feed_force_n(10000);
  p.set_flow_rate_l_min(50);
  p.set_kinematic_viscosity_m2_s(1e-6);
  p.set_density_kg_m3(1000);
  p.set_friction_coefficient(mu);
  p.set_formation_modulus_pa(52e9);
  p.set_pump_pressure_pa(0.5e6);
  return p;
}

std::string recompute(v1::RecomputationService::Stub& st, const v1::OperatingPoint& p,
                      const std::string& fidelity) {
  grpc::ClientContext ctx;
  v1::SubmitRecomputationRequest req;
  *req.mutable_recomputation()->mutable_point() = p;
  req.mutable_recomputation()->set_fidelity(fidelity);
  req.mutable_recomputation()->set_fluid_model("added-mass");
  v1::Recomputation out;
  const grpc::Status s = st.SubmitRecomputation(&ctx, req, &out);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return out.name();
}

v1::Recomputation waitDone(v1::RecomputationService::Stub& st, const std::string& name) {
  v1::Recomputation job;
  for (int i = 0; i < 3000; ++i) {
    grpc::ClientContext c;
    v1::GetRecomputationRequest r;
    r.set_name(name);
    EXPECT_TRUE(st.GetRecomputation(&c, r, &job).ok());
    if (job.state() == v1::RECOMPUTATION_STATE_SUCCEEDED ||
        job.state() == v1::RECOMPUTATION_STATE_FAILED)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return job;
}

}  // namespace

TEST(RecomputationFeedback, ExportedRunsJoinANewModelVersionThatReloadServes) {
  const fs::path dir = freshDir("loop");
  const std::string cli = ANNULUS_CLI;
  const fs::path config = smallStructureCalibration(dir);
  const std::string cache = (dir / "cache").string();
  int rc = 0;
  std::string out = runShell(cli + " calibrate " + config.string() + " --out " +
                                 (dir / "v1.json").string() + " --cache-dir " + cache + " --jobs 2",
                             &rc);
  ASSERT_EQ(rc, 0) << out;

  ServerConfig sc;
  sc.listenAddress = "127.0.0.1:0";
  sc.metricsAddress = "";
  sc.modelPath = (dir / "v1.json").string();
  sc.dataDir = (dir / "var").string();
  sc.auth = annulus::server::AuthMode::None;  // the calls of this test are about the data flow
  Server server(sc);
  auto st = v1::RecomputationService::NewStub(
      grpc::CreateChannel(server.grpcTarget(), grpc::InsecureChannelCredentials()));
  const std::string a = recompute(*st, point(420, 0.31), "calibration");
  const std::string b = recompute(*st, point(610, 0.24), "calibration");
  for (const auto& name : {a, b}) {
    const v1::Recomputation job = waitDone(*st, name);
    ASSERT_EQ(job.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << job.error();
    EXPECT_EQ(job.fluid_model(), "added-mass");
    // The model's prediction sits beside the run's figures.
    const nlohmann::json s = nlohmann::json::parse(job.summary_json());
    EXPECT_TRUE(s["model_prediction_at_point"]["friction_torque_Nm"].contains("mean"))
        << s["model_prediction_at_point"].dump();
  }

  const fs::path exported = dir / "exported";
  out = runShell(
      cli + " client export-runs --target " + server.grpcTarget() + " --out " + exported.string(),
      &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("wrote 2 finished recomputations"), std::string::npos) << out;

  out = runShell(cli + " calibrate " + config.string() + " --out " + (dir / "v2.json").string() +
                     " --cache-dir " + cache + " --add-runs " + exported.string(),
                 &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("8 from cache, 0 executed on local, 2 added"), std::string::npos) << out;
  const nlohmann::json v2 = nlohmann::json::parse(readFile(dir / "v2.json"));
  EXPECT_NE(v2["provenance"]["design"].get<std::string>().find("+ 2 added runs"),
            std::string::npos);

  // The new version is served after ReloadModel, with the extra training runs.
  auto adv = v1::AdvisoryService::NewStub(
      grpc::CreateChannel(server.grpcTarget(), grpc::InsecureChannelCredentials()));
  grpc::ClientContext rctx;
  v1::ReloadModelRequest rr;
  rr.set_path((dir / "v2.json").string());
  v1::ReloadModelResponse resp;
  ASSERT_TRUE(adv->ReloadModel(&rctx, rr, &resp).ok());
  EXPECT_EQ(resp.model().training_runs(), 10);

  // Near an added point the new model is closer to the full run than the old one was.
  const v1::Recomputation ja = waitDone(*st, a);
  const nlohmann::json sa = nlohmann::json::parse(ja.summary_json());
  const double truth = sa["friction_torque_Nm"]["mean"].get<double>();
  const double before = sa["model_prediction_at_point"]["friction_torque_Nm"]["mean"].get<double>();
  grpc::ClientContext pctx;
  v1::PredictRequest pr;
  *pr.mutable_point() = point(420, 0.31);
  v1::PredictResponse pres;
  ASSERT_TRUE(adv->Predict(&pctx, pr, &pres).ok());
  const double after = pres.prediction().friction_torque_nm().mean();
  EXPECT_LE(std::abs(after - truth), std::max(std::abs(before - truth), 0.01 * std::abs(truth)))
      << "truth " << truth << " before " << before << " after " << after;

  // A run at another resolution preset is not the same physics sample: refused, naming the file.
  const std::string c = recompute(*st, point(500, 0.3), "standard");
  ASSERT_EQ(waitDone(*st, c).state(), v1::RECOMPUTATION_STATE_SUCCEEDED);
  const fs::path mixed = dir / "mixed";
  out = runShell(
      cli + " client export-runs --target " + server.grpcTarget() + " --out " + mixed.string(),
      &rc);
  ASSERT_EQ(rc, 0) << out;
  out = runShell(cli + " calibrate " + config.string() + " --out " + (dir / "v3.json").string() +
                     " --cache-dir " + cache + " --add-runs " + mixed.string(),
                 &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find(c.substr(c.find('/') + 1) + ".json"), std::string::npos) << out;
  EXPECT_NE(out.find("cannot join this calibration"), std::string::npos) << out;
  EXPECT_NE(out.find("calibration preset"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "v3.json"));
}
