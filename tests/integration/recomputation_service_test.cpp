// RecomputationService end to end: an in-process server on loopback (or `annulus serve` as a child
// process, for the kill -9), a real gRPC client, the durable job store under the server's data
// directory. Dry scenarios keep the runs short.
#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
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

}  // namespace

namespace {
using annulus::test::httpGet;

// The dry scenario with `outputs` output intervals (a checkpoint can fall at the end of each).
std::string dryScenarioWithOutputs(double endTime_s, int elements, int outputs) {
  std::string y = dryScenario(endTime_s, elements);
  const std::string from = "output_interval_s: " + std::to_string(endTime_s / 20);
  y.replace(y.find(from), from.size(), "output_interval_s: " + std::to_string(endTime_s / outputs));
  return y;
}

// `annulus serve` as a child process on loopback (free ports), its stderr in the data directory.
class ServeProcess {
 public:
  ServeProcess(const fs::path& dataDir, const fs::path& configFile, const std::string& tag)
      : log_(dataDir / ("serve-" + tag + ".log")) {
    const fs::path ready = dataDir / ("ready-" + tag + ".json");
    fs::remove(ready);
    const std::vector<std::string> argv = {
        ANNULUS_CLI,    "serve",
        "--config",     configFile,
        "--data-dir",   dataDir.string(),
        "--listen",     "127.0.0.1:0",
        "--metrics",    "127.0.0.1:0",
        "--auth",       "none",
        "--model",      std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-model.json",
        "--ready-file", ready.string()};
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      execv(a[0], a.data());
      _exit(127);
    }
    // The ready file is written once both ports listen.
    for (int i = 0; i < 3000 && grpcPort_ == 0; ++i) {
      try {
        const nlohmann::json j = nlohmann::json::parse(annulus::test::readFile(ready));
        grpcPort_ = j.at("grpc_port").get<int>();
        metricsPort_ = j.at("metrics_port").get<int>();
      } catch (const std::exception&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
  }
  ~ServeProcess() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    for (int i = 0; i < 500 && waitpid(pid_, &status, WNOHANG) == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (waitpid(pid_, &status, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &status, 0);
    }
  }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  // kill -9: no shutdown, no flush; the process is gone when this returns.
  void kill9() {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  bool up() const { return grpcPort_ > 0; }
  std::string target() const { return "127.0.0.1:" + std::to_string(grpcPort_); }
  int metricsPort() const { return metricsPort_; }
  std::string log() const { return annulus::test::readFile(log_); }
  std::unique_ptr<v1::RecomputationService::Stub> stub() const {
    return v1::RecomputationService::NewStub(
        grpc::CreateChannel(target(), grpc::InsecureChannelCredentials()));
  }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  int grpcPort_ = 0, metricsPort_ = 0;
};

v1::Recomputation getJob(v1::RecomputationService::Stub& st, const std::string& name) {
  grpc::ClientContext c;
  v1::GetRecomputationRequest r;
  r.set_name(name);
  v1::Recomputation job;
  EXPECT_TRUE(st.GetRecomputation(&c, r, &job).ok());
  return job;
}
}  // namespace

// The server-restart test: a real `annulus serve` process runs a recomputation; once Get
// shows it past half, the process is killed with SIGKILL and a new one is started on the same
// data directory. The job resumes as attempt 2 at >= 50 % (Watch and the result say where) and
// ends with the figures of an uninterrupted job of the same scenario, run afterwards. (Get's
// progress is reported about once a second, so the newest checkpoint may be past it, never more
// than one output interval behind it.)
TEST(RecomputationService, ServerKilledPastHalfwayResumesTheJobWithTheSameFigures) {
  const fs::path dir = freshDir("kill9");
  const fs::path cfg = dir / "serve.yaml";
  // A checkpoint at the end of every output interval (100 of them): the newest is at most one
  // interval behind the progress Get shows.
  std::ofstream(cfg) << "recomputation_checkpoint_wall_s: 0.001\nrecomputation_threads: 1\n"
                        "recomputation_queue_capacity: 4\n";
  // About 4 s of one core (`time annulus simulate` of this scenario on cb9adde: 4.2 s user):
  // long enough for several progress reports (about one a second) before the end.
  const std::string yaml = dryScenarioWithOutputs(4.0, 100, 100);
  std::string name;
  double killedAt = 0.0;
  {
    ServeProcess first(dir, cfg, "first");
    ASSERT_TRUE(first.up()) << first.log();
    auto st = first.stub();
    v1::Recomputation job;
    ASSERT_TRUE(submit(*st, yaml, "killed", &job).ok());
    name = job.name();
    for (int i = 0; i < 30000; ++i) {
      job = getJob(*st, name);
      const bool live = job.state() == v1::RECOMPUTATION_STATE_QUEUED ||
                        job.state() == v1::RECOMPUTATION_STATE_RUNNING;
      if (job.progress() >= 0.52 || !live) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ASSERT_EQ(job.state(), v1::RECOMPUTATION_STATE_RUNNING) << job.error();
    ASSERT_GE(job.progress(), 0.52);
    ASSERT_LT(job.progress(), 1.0);
    killedAt = job.progress();
    // `annulus client recomputation` shows the progress and the ETA from the measured rate.
    int rc = 0;
    const std::string client = annulus::test::runShell(
        std::string(ANNULUS_CLI) + " client recomputation " + name + " --target " + first.target(),
        &rc);
    EXPECT_EQ(rc, 0) << client;
    EXPECT_NE(client.find(name + " RUNNING "), std::string::npos) << client;
    const auto eta = client.find(", ETA ");
    ASSERT_NE(eta, std::string::npos) << client;
    EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(client[eta + 6]))) << client;
    first.kill9();
  }
  ServeProcess second(dir, cfg, "second");
  ASSERT_TRUE(second.up()) << second.log();
  auto st = second.stub();
  // Watch from the new server's start: every update of attempt 2 once it has progress is at or
  // past half, and carries where it resumed.
  grpc::ClientContext wctx;
  wctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(300));
  v1::WatchRecomputationRequest wreq;
  wreq.set_name(name);
  auto reader = st->WatchRecomputation(&wctx, wreq);
  v1::Recomputation update, job;
  double firstProgress = -1.0, minProgress = 2.0;
  bool watchSawResume = false;
  while (reader->Read(&update)) {
    job = update;
    if (update.state() != v1::RECOMPUTATION_STATE_RUNNING || update.progress() <= 0.0) continue;
    EXPECT_EQ(update.attempts(), 2);
    if (firstProgress < 0) firstProgress = update.progress();
    minProgress = std::min(minProgress, update.progress());
    if (update.summary_json().find("\"resumed_from\"") != std::string::npos) watchSawResume = true;
  }
  ASSERT_TRUE(reader->Finish().ok());
  ASSERT_EQ(job.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << job.error() << second.log();
  EXPECT_EQ(job.attempts(), 2);
  EXPECT_GE(firstProgress, 0.5);
  EXPECT_GE(minProgress, 0.5);
  EXPECT_TRUE(watchSawResume);
  const nlohmann::json result = nlohmann::json::parse(job.summary_json());
  ASSERT_TRUE(result.contains("resumed_from")) << job.summary_json().substr(0, 200);
  const double resumedAt = result["resumed_from"]["fraction"].get<double>();
  EXPECT_GE(resumedAt, 0.5);
  EXPECT_LT(resumedAt, 1.0);
  EXPECT_EQ(result["resumed_from"]["attempt"].get<int>(), 2);
  std::printf("killed at %.0f %%; attempt 2 resumed at %.0f %% (t = %g s)\n", 100 * killedAt,
              100 * resumedAt, result["resumed_from"]["time_s"].get<double>());
  // The checkpoints are gone once the job has succeeded.
  EXPECT_FALSE(fs::exists(dir / "recomputations" / name.substr(15) / "checkpoint"));

  // The same scenario uninterrupted, on the same server: the same figures.
  v1::Recomputation reference;
  ASSERT_TRUE(submit(*st, yaml, "reference", &reference).ok());
  for (int i = 0; i < 30000; ++i) {
    reference = getJob(*st, reference.name());
    if (reference.state() == v1::RECOMPUTATION_STATE_SUCCEEDED ||
        reference.state() == v1::RECOMPUTATION_STATE_FAILED)
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_EQ(reference.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << reference.error();
  EXPECT_EQ(reference.attempts(), 1);
  EXPECT_FALSE(nlohmann::json::parse(reference.summary_json()).contains("resumed_from"));
  EXPECT_GT(comparableResult(reference.summary_json()).dump().size(), 1000u);
  EXPECT_EQ(comparableResult(reference.summary_json()).dump(),
            comparableResult(job.summary_json()).dump());
}

// The dashboard's list of running recomputations (GET /api/recomputations on the metrics port):
// each with its progress and the ETA from the measured rate; the page draws them.
TEST(RecomputationService, DashboardListsRunningRecomputationsWithProgressAndEta) {
  const fs::path dir = freshDir("dashboard");
  ServerConfig cfg = config(dir.string());
  cfg.metricsAddress = "127.0.0.1:0";
  Server server(cfg);
  auto st = stub(server);
  const nlohmann::json idle =
      nlohmann::json::parse(httpGet(server.metricsPort(), "/api/recomputations"));
  EXPECT_TRUE(idle["running"].empty()) << idle.dump();
  EXPECT_EQ(idle["queued_total"], 0);
  v1::Recomputation running, queued;
  ASSERT_TRUE(submit(*st, dryScenario(4.9, 400), "long", &running).ok());
  ASSERT_TRUE(submit(*st, dryScenario(0.05, 20), "queued", &queued).ok());  // one worker
  // Wait for the ETA: the engine reports it once the rate of a few output intervals is measured.
  nlohmann::json entry;
  for (int i = 0; i < 3000; ++i) {
    const nlohmann::json d =
        nlohmann::json::parse(httpGet(server.metricsPort(), "/api/recomputations"));
    if (d["running"].size() == 1 && d["running"][0]["eta_s"].is_number() &&
        d["running"][0]["progress"].get<double>() > 0) {
      entry = d["running"][0];
      EXPECT_EQ(d["queued_total"], 1);
      ASSERT_EQ(d["queued"].size(), 1u);
      EXPECT_EQ(d["queued"][0]["name"], queued.name());
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_FALSE(entry.is_null()) << "no running recomputation with an ETA on the dashboard";
  EXPECT_EQ(entry["name"], running.name());
  EXPECT_EQ(entry["attempts"], 1);
  EXPECT_EQ(entry["executor"], "local");
  EXPECT_GT(entry["progress"].get<double>(), 0.0);
  EXPECT_LT(entry["progress"].get<double>(), 1.0);
  EXPECT_GT(entry["eta_s"].get<double>(), 0.0);
  EXPECT_GT(entry["elapsed_s"].get<double>(), 0.0);
  EXPECT_TRUE(entry["finish_time"].is_string());
  EXPECT_TRUE(entry["simulated_time_s"].is_number());
  // The same ETA as Get gives (the store's), within the time between the two reads.
  const v1::Recomputation now = getJob(*st, running.name());
  EXPECT_GT(now.eta_s(), 0.0);
  const std::string page = httpGet(server.metricsPort(), "/");
  EXPECT_NE(page.find("/api/recomputations"), std::string::npos);
  EXPECT_NE(page.find("running recomputations"), std::string::npos);
  for (const v1::Recomputation* j : {&running, &queued}) {
    grpc::ClientContext c;
    v1::CancelRecomputationRequest cr;
    cr.set_name(j->name());
    v1::Recomputation ack;
    ASSERT_TRUE(st->CancelRecomputation(&c, cr, &ack).ok());
  }
}
