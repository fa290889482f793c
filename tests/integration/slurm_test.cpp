// The Slurm backend against a real single-node Slurm (munged + slurmctld + slurmd started by
// tests/slurm/single-node.sh in a temporary directory, on free loopback ports): calibration runs
// as sbatch jobs give the same model as local runs; recomputation jobs run, report progress,
// cancel with scancel, re-attach after a server restart, and carry a failed job's own message.
#include "jobs/slurm.hpp"

#include <arpa/inet.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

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
  return annulus::test::freshDir("annulus-slurm", name);
}
std::string dryScenario(double endTime_s, int elements) {
  return annulus::test::dryScenario(ANNULUS_SOURCE_DIR, endTime_s, elements);
}

int freePort(int& holder) {
  holder = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  if (bind(holder, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return 0;
  socklen_t len = sizeof a;
  getsockname(holder, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

// A throw-away cluster for one test process.
class SlurmCluster {
 public:
  explicit SlurmCluster(const std::string& name) : dir_(freshDir(name) / "cluster") {
    int h1 = -1, h2 = -1;
    const int p1 = freePort(h1), p2 = freePort(h2);
    close(h1);
    close(h2);
    const std::string script = std::string(ANNULUS_SOURCE_DIR) + "/tests/slurm/single-node.sh";
    int rc = 0;
    output_ = runShell("ANNULUS_SLURMCTLD_PORT=" + std::to_string(p1) + " ANNULUS_SLURMD_PORT=" +
                           std::to_string(p2) + " " + script + " start " + dir_.string(),
                       &rc);
    up_ = rc == 0;
  }
  ~SlurmCluster() {
    runShell(std::string(ANNULUS_SOURCE_DIR) + "/tests/slurm/single-node.sh stop " + dir_.string(),
             nullptr);
  }
  bool up() const { return up_; }
  const std::string& output() const { return output_; }
  std::string conf() const { return (dir_ / "slurm.conf").string(); }

 private:
  fs::path dir_;
  bool up_ = false;
  std::string output_;
};

// A small version of the analytic test-fixture calibration (16 + 4 runs).
fs::path smallCalibration(const fs::path& dir) {
  std::string y =
      readFile(std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-calibration.yaml");
  auto rep = [&](const std::string& from, const std::string& to) {
    y.replace(y.find(from), from.size(), to);
  };
  rep("scenario: ../../models/scenarios/paper-benchmark.yaml",
      "scenario: " + std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  rep("initial_runs: 48", "initial_runs: 16");
  rep("adaptive_runs: 8", "adaptive_runs: 4");
  rep("restarts: 4", "restarts: 1");
  const fs::path p = dir / "calibration.yaml";
  std::ofstream(p) << y;
  return p;
}

nlohmann::json withoutRunMetadata(nlohmann::json m) {
  m.erase("created_at");
  m.erase("checksum");
  m.erase("provenance");
  return m;
}

ServerConfig slurmServer(const fs::path& dir, const SlurmCluster& cluster) {
  ServerConfig c;
  c.listenAddress = "127.0.0.1:0";
  c.metricsAddress = "";
  c.modelPath = std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-model.json";
  c.dataDir = dir.string();
  c.recomputationExecutor = "slurm";
  c.slurm.slurmConf = cluster.conf();
  c.slurm.sharedDir = (dir / "shared").string();
  c.slurm.annulusBinary = ANNULUS_CLI;
  c.slurm.pollInterval_s = 0.1;
  c.auth = annulus::server::AuthMode::None;  // these tests are about the executor, not the token
  return c;
}

std::unique_ptr<v1::RecomputationService::Stub> stub(const Server& s) {
  return v1::RecomputationService::NewStub(
      grpc::CreateChannel(s.grpcTarget(), grpc::InsecureChannelCredentials()));
}

v1::Recomputation submit(v1::RecomputationService::Stub& st, const std::string& yaml) {
  grpc::ClientContext ctx;
  v1::SubmitRecomputationRequest req;
  req.mutable_recomputation()->set_scenario_yaml(yaml);
  req.mutable_recomputation()->set_fidelity("as_given");
  v1::Recomputation out;
  const grpc::Status s = st.SubmitRecomputation(&ctx, req, &out);
  EXPECT_TRUE(s.ok()) << s.error_message();
  return out;
}

v1::Recomputation get(v1::RecomputationService::Stub& st, const std::string& name) {
  grpc::ClientContext c;
  v1::GetRecomputationRequest r;
  r.set_name(name);
  v1::Recomputation job;
  EXPECT_TRUE(st.GetRecomputation(&c, r, &job).ok());
  return job;
}

template <class Pred>
v1::Recomputation waitFor(v1::RecomputationService::Stub& st, const std::string& name,
                          double timeout_s, Pred pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  v1::Recomputation job = get(st, name);
  while (!pred(job) && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    job = get(st, name);
  }
  return job;
}

bool terminal(const v1::Recomputation& j) {
  return j.state() == v1::RECOMPUTATION_STATE_SUCCEEDED ||
         j.state() == v1::RECOMPUTATION_STATE_FAILED ||
         j.state() == v1::RECOMPUTATION_STATE_CANCELLED;
}

}  // namespace

TEST(SlurmBackend, CalibrationOnSlurmGivesTheSameModelAsLocalRuns) {
  SlurmCluster cluster("calibrate");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const fs::path dir = freshDir("calibrate-runs");
  const fs::path config = smallCalibration(dir);
  const std::string cli = ANNULUS_CLI;
  int rc = 0;
  const std::string local =
      runShell(cli + " calibrate " + config.string() + " --out " + (dir / "local.json").string() +
                   " --cache-dir " + (dir / "local-cache").string(),
               &rc);
  ASSERT_EQ(rc, 0) << local;
  const std::string slurm = runShell(
      "SLURM_CONF=" + cluster.conf() + " " + cli + " calibrate " + config.string() + " --out " +
          (dir / "slurm.json").string() + " --cache-dir " + (dir / "slurm-cache").string() +
          " --executor slurm --jobs 8 --slurm-dir " + (dir / "shared").string(),
      &rc);
  ASSERT_EQ(rc, 0) << slurm;
  EXPECT_NE(slurm.find("executed on slurm"), std::string::npos) << slurm;
  EXPECT_NE(slurm.find("[slurm] slurm array job"), std::string::npos) << slurm;
  // Every run went through sbatch job arrays (16 initial, 4 adaptive): one directory per scenario
  // with its result and exit code 0, and one directory per array.
  int runDirs = 0, arrays = 0;
  for (const auto& e : fs::directory_iterator(dir / "shared" / "calibration")) {
    if (e.path().filename().string().rfind("array-", 0) == 0) {
      ++arrays;
      continue;
    }
    EXPECT_TRUE(fs::exists(e.path() / "result.json")) << e.path();
    EXPECT_EQ(readFile(e.path() / "exit_code"), "0\n") << e.path();
    ++runDirs;
  }
  EXPECT_EQ(runDirs, 20);
  EXPECT_EQ(arrays, 2);
  const auto a = withoutRunMetadata(nlohmann::json::parse(readFile(dir / "local.json")));
  const auto b = withoutRunMetadata(nlohmann::json::parse(readFile(dir / "slurm.json")));
  EXPECT_EQ(a.dump(), b.dump()) << "the same runs through Slurm must give the same model";
}

TEST(SlurmBackend, FailedCalibrationRunCarriesTheJobsOwnMessage) {
  SlurmCluster cluster("calibrate-fail");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const fs::path dir = freshDir("calibrate-fail-runs");
  const fs::path config = smallCalibration(dir);
  const fs::path broken = dir / "broken-annulus.sh";
  std::ofstream(broken)
      << "#!/bin/sh\necho 'solver diverged at t = 0.125 s (test double)' >&2\nexit 3\n";
  fs::permissions(broken, fs::perms::owner_all);
  int rc = 0;
  const std::string out =
      runShell("SLURM_CONF=" + cluster.conf() + " " + std::string(ANNULUS_CLI) + " calibrate " +
                   config.string() + " --out " + (dir / "m.json").string() +
                   " --executor slurm --jobs 2 --slurm-dir " + (dir / "shared").string() +
                   " --slurm-annulus " + broken.string(),
               &rc);
  EXPECT_NE(rc, 0) << out;
  EXPECT_NE(out.find("solver diverged at t = 0.125 s"), std::string::npos) << out;
  EXPECT_NE(out.find("failed with exit 3"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir / "m.json"));
}

TEST(SlurmBackend, RecomputationRunsAsASlurmJobWithProgressAndTheSameSummaryKeys) {
  SlurmCluster cluster("recompute");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const fs::path dir = freshDir("recompute-server");
  Server server(slurmServer(dir, cluster));
  auto st = stub(server);
  const v1::Recomputation job = submit(*st, dryScenario(0.3, 30));
  std::vector<double> progress;
  const v1::Recomputation done = waitFor(*st, job.name(), 300, [&](const v1::Recomputation& j) {
    if (progress.empty() || progress.back() != j.progress()) progress.push_back(j.progress());
    return terminal(j);
  });
  ASSERT_EQ(done.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << done.error();
  EXPECT_EQ(done.executor(), "slurm");
  EXPECT_FALSE(done.slurm_job_id().empty());
  EXPECT_DOUBLE_EQ(done.progress(), 1.0);
  const nlohmann::json summary = nlohmann::json::parse(done.summary_json());
  EXPECT_TRUE(summary["friction_torque_Nm"]["mean"].is_number());
  EXPECT_EQ(summary["executor"]["slurm_job_id"], done.slurm_job_id());
  EXPECT_TRUE(fs::exists(dir / "shared" / "recomputations" / job.name().substr(15) / "out" /
                         "summary.json"));
  // The same scenario run locally gives the same figures (same code, same numbers).
  ServerConfig lc = slurmServer(freshDir("recompute-local"), cluster);
  lc.recomputationExecutor = "local";
  Server localServer(lc);
  auto lst = stub(localServer);
  const v1::Recomputation ljob = submit(*lst, dryScenario(0.3, 30));
  const v1::Recomputation ldone = waitFor(*lst, ljob.name(), 300, terminal);
  ASSERT_EQ(ldone.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << ldone.error();
  EXPECT_EQ(ldone.executor(), "local");
  const nlohmann::json ls = nlohmann::json::parse(ldone.summary_json());
  EXPECT_EQ(ls["friction_torque_Nm"].dump(), summary["friction_torque_Nm"].dump());
  EXPECT_EQ(ls["scenario_hash"], summary["scenario_hash"]);
}

// Every key ending in wall_time_s, the rank count and the executor (job id, tasks) may differ.
nlohmann::json withoutClockAndExecutor(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      const std::string clock = "wall_time_s";
      if (k == "mpi_ranks" || k == "executor" ||
          (k.size() >= clock.size() &&
           k.compare(k.size() - clock.size(), clock.size(), clock) == 0))
        continue;
      out[k] = withoutClockAndExecutor(it.value());
    }
    return out;
  }
  if (j.is_array())
    for (auto& e : j) e = withoutClockAndExecutor(e);
  return j;
}

TEST(SlurmBackend, TasksFollowTheStripsWithinTheConfiguredMaximum) {
  using annulus::jobs::recomputationTasks;
  EXPECT_EQ(recomputationTasks(10, true, 1), 1);  // the default: one process
  EXPECT_EQ(recomputationTasks(10, true, 4), 4);
  EXPECT_EQ(recomputationTasks(2, true, 8), 2);
  EXPECT_EQ(recomputationTasks(2, false, 8), 1);  // one-way: no strip exchange over ranks
  EXPECT_EQ(recomputationTasks(0, true, 8), 1);   // dry run
  const auto argv = annulus::jobs::mpiLaunch(2, 3, {"annulus", "simulate"});
  ASSERT_EQ(argv.size(), 7u);
  EXPECT_EQ(argv[0], "srun");
  EXPECT_EQ(argv[1], "--mpi=pmix");
  EXPECT_EQ(argv[4], "--cpus-per-task=3");
  EXPECT_EQ(annulus::jobs::mpiLaunch(1, 3, {"annulus"}).size(), 1u);
}

// A two-way recomputation of 2 strips with slurm_max_tasks 2 runs as one job of 2 tasks
// (srun --mpi=pmix, one MPI rank per strip) and gives the one-task job's figures exactly.
TEST(SlurmBackend, TwoTaskRecomputationGivesTheSerialFigures) {
#ifndef ANNULUS_WITH_MPI
  GTEST_SKIP() << "built without MPI: `annulus simulate` runs one rank only";
#else
  SlurmCluster cluster("recompute-mpi");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const std::string yaml = annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
  auto runWith = [&](const std::string& name, int maxTasks, fs::path* runDir) {
    const fs::path dir = freshDir(name);
    ServerConfig c = slurmServer(dir, cluster);
    c.slurm.maxTasks = maxTasks;
    Server server(c);
    auto st = stub(server);
    const v1::Recomputation job = submit(*st, yaml);
    const v1::Recomputation done = waitFor(*st, job.name(), 300, terminal);
    EXPECT_EQ(done.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << done.error();
    *runDir = dir / "shared" / "recomputations" / job.name().substr(15);
    return done.summary_json().empty() ? nlohmann::json()
                                       : nlohmann::json::parse(done.summary_json());
  };
  fs::path serialDir, mpiDir;
  const nlohmann::json serial = runWith("recompute-mpi-1", 1, &serialDir);
  const nlohmann::json mpi = runWith("recompute-mpi-2", 2, &mpiDir);
  ASSERT_FALSE(serial.is_null());
  ASSERT_FALSE(mpi.is_null());
  EXPECT_EQ(serial["executor"]["slurm_tasks"], 1);
  EXPECT_EQ(mpi["executor"]["slurm_tasks"], 2);
  EXPECT_EQ(serial["solver"]["mpi_ranks"], 1);
  EXPECT_EQ(mpi["solver"]["mpi_ranks"], 2);
  ASSERT_EQ(mpi["coupling"]["strips"].size(), 2u);
  const std::string script = readFile(mpiDir / "job.sh");
  EXPECT_NE(script.find("'srun' '--mpi=pmix'"), std::string::npos) << script;
  EXPECT_EQ(readFile(serialDir / "job.sh").find("srun"), std::string::npos);
  EXPECT_NE(readFile(mpiDir / "stderr.txt").find("2 MPI ranks share 2 fluid strips"),
            std::string::npos)
      << readFile(mpiDir / "stderr.txt");
  const nlohmann::json a = withoutClockAndExecutor(serial), b = withoutClockAndExecutor(mpi);
  EXPECT_GT(a.dump().size(), 1000u);
  EXPECT_EQ(a.dump(), b.dump()) << "a 2-task job must give the 1-task job's figures";
#endif
}

TEST(SlurmBackend, CancelScancelsAndRestartReattachesToTheRunningSlurmJob) {
  SlurmCluster cluster("cancel");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const fs::path dir = freshDir("cancel-server");
  std::string reattachName, slurmId;
  {
    Server server(slurmServer(dir, cluster));
    auto st = stub(server);
    // Cancel: the Slurm job is scancelled and the recomputation is CANCELLED.
    const v1::Recomputation victim = submit(*st, dryScenario(4.0, 60));
    const v1::Recomputation running =
        waitFor(*st, victim.name(), 120, [](const v1::Recomputation& j) {
          return j.state() == v1::RECOMPUTATION_STATE_RUNNING && !j.slurm_job_id().empty();
        });
    ASSERT_EQ(running.state(), v1::RECOMPUTATION_STATE_RUNNING);
    grpc::ClientContext c;
    v1::CancelRecomputationRequest cr;
    cr.set_name(victim.name());
    v1::Recomputation ack;
    ASSERT_TRUE(st->CancelRecomputation(&c, cr, &ack).ok());
    const auto t0 = std::chrono::steady_clock::now();
    const v1::Recomputation cancelled = waitFor(*st, victim.name(), 30, terminal);
    EXPECT_EQ(cancelled.state(), v1::RECOMPUTATION_STATE_CANCELLED);
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
    annulus::jobs::SlurmConfig sc;
    sc.sharedDir = (dir / "probe").string();
    sc.slurmConf = cluster.conf();
    const annulus::jobs::SlurmClient probe(sc);
    annulus::jobs::SlurmState state = annulus::jobs::SlurmState::Running;
    for (int i = 0; i < 100 && state != annulus::jobs::SlurmState::Cancelled; ++i) {
      state = probe.status(running.slurm_job_id()).state;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    EXPECT_EQ(state, annulus::jobs::SlurmState::Cancelled);

    // Restart: a job running on Slurm when the server stops keeps running there, and the next
    // server re-attaches to it instead of submitting it again.
    const v1::Recomputation job = submit(*st, dryScenario(0.8, 40));
    const v1::Recomputation r = waitFor(*st, job.name(), 120, [](const v1::Recomputation& j) {
      return j.state() == v1::RECOMPUTATION_STATE_RUNNING && !j.slurm_job_id().empty();
    });
    ASSERT_EQ(r.state(), v1::RECOMPUTATION_STATE_RUNNING);
    reattachName = job.name();
    slurmId = r.slurm_job_id();
    server.shutdown(std::chrono::milliseconds(0));
  }
  Server server(slurmServer(dir, cluster));
  auto st = stub(server);
  const v1::Recomputation done = waitFor(*st, reattachName, 300, terminal);
  ASSERT_EQ(done.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << done.error();
  EXPECT_EQ(done.attempts(), 2);
  EXPECT_EQ(done.slurm_job_id(), slurmId) << "re-attached, not submitted again";
}

TEST(SlurmBackend, FailedRecomputationJobCarriesTheSolversMessage) {
  SlurmCluster cluster("fail");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const fs::path dir = freshDir("fail-server");
  const fs::path broken = dir / "broken-annulus.sh";
  std::ofstream(broken) << "#!/bin/sh\necho 'structure: Newton did not converge at t = 0.02 s "
                           "(test double)' >&2\nexit 1\n";
  fs::permissions(broken, fs::perms::owner_all);
  ServerConfig c = slurmServer(dir, cluster);
  c.slurm.annulusBinary = broken.string();
  Server server(c);
  auto st = stub(server);
  const v1::Recomputation job = submit(*st, dryScenario(0.05, 20));
  const v1::Recomputation done = waitFor(*st, job.name(), 120, terminal);
  ASSERT_EQ(done.state(), v1::RECOMPUTATION_STATE_FAILED);
  EXPECT_NE(done.error().find("Newton did not converge at t = 0.02 s"), std::string::npos)
      << done.error();
  EXPECT_NE(done.error().find("FAILED"), std::string::npos) << done.error();
}

TEST(SlurmBackend, ClearErrorsForAMissingSharedDirectoryOrClientTools) {
  annulus::jobs::SlurmConfig sc;
  try {
    annulus::jobs::SlurmClient c(sc);
    FAIL() << "no error for an empty shared directory";
  } catch (const annulus::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("slurm.shared_dir"), std::string::npos) << e.what();
  }
  sc.sharedDir = "/proc/annulus-not-writable";
  try {
    annulus::jobs::SlurmClient c(sc);
    FAIL() << "no error for an unwritable shared directory";
  } catch (const annulus::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/annulus-not-writable"), std::string::npos)
        << e.what();
  }
  const annulus::jobs::CommandResult r = annulus::jobs::runCommand({"annulus-no-such-tool"}, {}, 5);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("not installed"), std::string::npos) << r.err;
  const annulus::jobs::CommandResult t = annulus::jobs::runCommand({"sleep", "5"}, {}, 0.2);
  EXPECT_EQ(t.exitCode, -1);
  EXPECT_NE(t.err.find("killed"), std::string::npos) << t.err;
}
