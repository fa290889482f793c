// RecomputationService end to end: an in-process server on loopback, a real gRPC client, the
// durable job store under the server's data directory. Dry scenarios keep the runs short.
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "annulus/run/checkpoint.hpp"
#include "annulus/v1/recomputation.grpc.pb.h"
#include "server/server.hpp"
#include "support/test_helpers.hpp"
#include "support/test_server.hpp"

namespace fs = std::filesystem;
namespace v1 = annulus::v1;
using annulus::server::Server;
using annulus::server::ServerConfig;

namespace {
std::string dryScenario(double endTime_s, int elements) {
  return annulus::test::dryScenario(ANNULUS_SOURCE_DIR, endTime_s, elements);
}

ServerConfig config(const std::string& dir) {
  ServerConfig c = annulus::test::testServerConfig(dir);
  c.metricsAddress = "";
  c.rulesPath.clear();
  c.recomputationQueueCapacity = 2;
  return c;
}

fs::path freshDir(const std::string& name) {
  return annulus::test::freshDir("annulus-recomp", name);
}

std::unique_ptr<v1::RecomputationService::Stub> stub(const Server& s) {
  return v1::RecomputationService::NewStub(annulus::test::channelTo(s));
}

grpc::Status submit(v1::RecomputationService::Stub& st, const std::string& yaml,
                    const std::string& requestId, v1::Recomputation* out,
                    const std::string& fidelity = "as_given") {
  grpc::ClientContext ctx;
  v1::SubmitRecomputationRequest req;
  req.mutable_recomputation()->set_scenario_yaml(yaml);
  req.mutable_recomputation()->set_fidelity(fidelity);
  req.set_request_id(requestId);
  return st.SubmitRecomputation(&ctx, req, out);
}
}  // namespace

TEST(RecomputationService, SubmitWatchCompleteGetListAndIdempotentRetry) {
  const fs::path dir = freshDir("basic");
  Server server(config(dir.string()));
  auto st = stub(server);
  // One worker: a long run submitted first holds the short one QUEUED until it is cancelled, so
  // the watch sees the short job before it ends however fast or loaded the machine is (a short
  // job alone can end before the watch opens, and then the watch rightly sends one update).
  v1::Recomputation blocker;
  ASSERT_TRUE(submit(*st, dryScenario(4.9, 400), "blocker", &blocker).ok());
  v1::Recomputation job;
  ASSERT_TRUE(submit(*st, dryScenario(0.05, 20), "req-42", &job).ok());
  EXPECT_EQ(job.name().rfind("recomputations/", 0), 0u);
  v1::Recomputation again;
  ASSERT_TRUE(submit(*st, dryScenario(0.05, 20), "req-42", &again).ok());
  EXPECT_EQ(again.name(), job.name());  // idempotent

  grpc::ClientContext wctx;
  wctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(120));
  v1::WatchRecomputationRequest wreq;
  wreq.set_name(job.name());
  auto reader = st->WatchRecomputation(&wctx, wreq);
  v1::Recomputation update;
  int updates = 0;
  v1::RecomputationState last = v1::RECOMPUTATION_STATE_UNSPECIFIED;
  v1::RecomputationState first = v1::RECOMPUTATION_STATE_UNSPECIFIED;
  while (reader->Read(&update)) {
    if (++updates == 1) {
      first = update.state();
      grpc::ClientContext cctx;
      v1::CancelRecomputationRequest c;
      c.set_name(blocker.name());
      v1::Recomputation cancelled;
      ASSERT_TRUE(st->CancelRecomputation(&cctx, c, &cancelled).ok());
    }
    last = update.state();
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(first, v1::RECOMPUTATION_STATE_QUEUED);
  EXPECT_GE(updates, 2);
  EXPECT_EQ(last, v1::RECOMPUTATION_STATE_SUCCEEDED);

  grpc::ClientContext gctx;
  v1::GetRecomputationRequest g;
  g.set_name(job.name());
  v1::Recomputation done;
  ASSERT_TRUE(st->GetRecomputation(&gctx, g, &done).ok());
  const nlohmann::json summary = nlohmann::json::parse(done.summary_json());
  EXPECT_TRUE(summary["friction_torque_Nm"]["mean"].is_number());
  EXPECT_DOUBLE_EQ(done.progress(), 1.0);
  EXPECT_EQ(done.attempts(), 1);

  grpc::ClientContext lctx;
  v1::ListRecomputationsRequest l;
  l.set_state(v1::RECOMPUTATION_STATE_SUCCEEDED);
  v1::ListRecomputationsResponse list;
  ASSERT_TRUE(st->ListRecomputations(&lctx, l, &list).ok());
  ASSERT_EQ(list.recomputations_size(), 1);
  EXPECT_EQ(list.recomputations(0).name(), job.name());
}

TEST(RecomputationService, BadScenarioCostLimitUnknownNameAndCancel) {
  const fs::path dir = freshDir("bad");
  Server server(config(dir.string()));
  auto st = stub(server);
  v1::Recomputation job;
  grpc::Status s = submit(*st, "string: {length_m: -1}", "", &job);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  s = submit(*st, dryScenario(50.0, 20), "", &job);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(s.error_message().find("simulation.end_time_s"), std::string::npos)
      << s.error_message();
  grpc::ClientContext gctx;
  v1::GetRecomputationRequest g;
  g.set_name("recomputations/nope");
  EXPECT_EQ(st->GetRecomputation(&gctx, g, &job).error_code(), grpc::StatusCode::NOT_FOUND);

  // A long dry run, cancelled while running: CANCELLED within 1 s.
  ASSERT_TRUE(submit(*st, dryScenario(4.9, 400), "", &job).ok());
  for (int i = 0; i < 400; ++i) {
    grpc::ClientContext c;
    v1::GetRecomputationRequest r;
    r.set_name(job.name());
    v1::Recomputation now;
    ASSERT_TRUE(st->GetRecomputation(&c, r, &now).ok());
    if (now.state() == v1::RECOMPUTATION_STATE_RUNNING) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  const auto t0 = std::chrono::steady_clock::now();
  grpc::ClientContext cctx;
  v1::CancelRecomputationRequest c;
  c.set_name(job.name());
  v1::Recomputation after;
  ASSERT_TRUE(st->CancelRecomputation(&cctx, c, &after).ok());
  v1::RecomputationState state = after.state();
  while (state != v1::RECOMPUTATION_STATE_CANCELLED &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(3)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    grpc::ClientContext q;
    v1::GetRecomputationRequest r;
    r.set_name(job.name());
    ASSERT_TRUE(st->GetRecomputation(&q, r, &after).ok());
    state = after.state();
  }
  EXPECT_EQ(state, v1::RECOMPUTATION_STATE_CANCELLED);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
}

TEST(RecomputationService, RestartRequeuesAndCompletesAnInterruptedJob) {
  const fs::path dir = freshDir("restart");
  std::string name;
  {
    Server server(config(dir.string()));
    auto st = stub(server);
    v1::Recomputation job;
    ASSERT_TRUE(submit(*st, dryScenario(0.6, 40), "", &job).ok());
    name = job.name();
    for (int i = 0; i < 400; ++i) {
      grpc::ClientContext c;
      v1::GetRecomputationRequest r;
      r.set_name(name);
      ASSERT_TRUE(st->GetRecomputation(&c, r, &job).ok());
      if (job.state() == v1::RECOMPUTATION_STATE_RUNNING) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    server.shutdown(std::chrono::milliseconds(0));  // interrupts the run
  }
  Server server(config(dir.string()));
  auto st = stub(server);
  v1::Recomputation job;
  for (int i = 0; i < 6000; ++i) {
    grpc::ClientContext c;
    v1::GetRecomputationRequest r;
    r.set_name(name);
    ASSERT_TRUE(st->GetRecomputation(&c, r, &job).ok());
    if (job.state() == v1::RECOMPUTATION_STATE_SUCCEEDED) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(job.state(), v1::RECOMPUTATION_STATE_SUCCEEDED);
  EXPECT_EQ(job.attempts(), 2);
}

namespace {
// The result without what may differ between an interrupted and an uninterrupted job: wall-clock
// keys, where it resumed, and who ran it.
nlohmann::json comparableResult(const std::string& text) {
  nlohmann::json j = nlohmann::json::parse(text);
  j.erase("resumed_from");
  j.erase("executor");
  std::function<void(nlohmann::json&)> strip = [&](nlohmann::json& x) {
    if (x.is_object()) {
      for (auto it = x.begin(); it != x.end();) {
        const std::string& k = it.key();
        if (k.size() >= 11 && k.compare(k.size() - 11, 11, "wall_time_s") == 0)
          it = x.erase(it);
        else
          strip(*it++);
      }
    } else if (x.is_array()) {
      for (auto& v : x) strip(v);
    }
  };
  strip(j);
  return j;
}

v1::Recomputation waitForEnd(v1::RecomputationService::Stub& st, const std::string& name,
                             double* firstProgress) {
  v1::Recomputation job;
  for (int i = 0; i < 30000; ++i) {
    grpc::ClientContext c;
    v1::GetRecomputationRequest r;
    r.set_name(name);
    EXPECT_TRUE(st.GetRecomputation(&c, r, &job).ok());
    if (firstProgress && *firstProgress < 0 && job.progress() > 0) *firstProgress = job.progress();
    if (job.state() == v1::RECOMPUTATION_STATE_SUCCEEDED ||
        job.state() == v1::RECOMPUTATION_STATE_FAILED)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return job;
}
}  // namespace

TEST(RecomputationService, JobInterruptedPastHalfwayResumesFromItsCheckpointWithTheSameFigures) {
  const std::string yaml = dryScenario(1.0, 40);
  // The uninterrupted job.
  std::string reference;
  {
    const fs::path dir = freshDir("resume-reference");
    Server server(config(dir.string()));
    auto st = stub(server);
    v1::Recomputation job;
    ASSERT_TRUE(submit(*st, yaml, "", &job).ok());
    job = waitForEnd(*st, job.name(), nullptr);
    ASSERT_EQ(job.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << job.error();
    reference = job.summary_json();
  }
  const fs::path dir = freshDir("resume");
  ServerConfig cfg = config(dir.string());
  cfg.recomputationCheckpointWall_s = 0.001;  // a checkpoint at every output interval
  std::string name;
  {
    Server server(cfg);
    auto st = stub(server);
    v1::Recomputation job;
    ASSERT_TRUE(submit(*st, yaml, "", &job).ok());
    name = job.name();
    // Stopped (as a kill would) once a checkpoint past half the run is on disk.
    bool pastHalf = false;
    for (int i = 0; i < 60000 && !pastHalf; ++i) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir / "recomputations", ec))
        if (auto h = annulus::run::newestCheckpointHeader(e.path()))
          pastHalf = 2 * h->outputsDone >= h->outputs;
      if (!pastHalf) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(pastHalf) << "no checkpoint past half the run";
    server.shutdown(std::chrono::milliseconds(0));
  }
  Server server(cfg);
  auto st = stub(server);
  double firstProgress = -1.0;
  const v1::Recomputation job = waitForEnd(*st, name, &firstProgress);
  ASSERT_EQ(job.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << job.error();
  EXPECT_EQ(job.attempts(), 2);
  // Attempt 2 went on from its checkpoint: its first progress and the result say so.
  EXPECT_GE(firstProgress, 0.5);
  const nlohmann::json result = nlohmann::json::parse(job.summary_json());
  ASSERT_TRUE(result.contains("resumed_from")) << job.summary_json().substr(0, 200);
  EXPECT_GE(result["resumed_from"]["fraction"].get<double>(), 0.5);
  EXPECT_EQ(result["resumed_from"]["attempt"].get<int>(), 2);
  std::printf("attempt 2 resumed at %.0f %% (t = %g s)\n",
              100 * result["resumed_from"]["fraction"].get<double>(),
              result["resumed_from"]["time_s"].get<double>());
  EXPECT_EQ(comparableResult(reference).dump(), comparableResult(job.summary_json()).dump());
  // The checkpoints are gone once the job has succeeded.
  for (const auto& e : fs::directory_iterator(dir / "recomputations"))
    EXPECT_FALSE(fs::exists(e.path() / "checkpoint")) << e.path();
}
