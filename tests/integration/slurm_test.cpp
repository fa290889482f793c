// The Slurm backend against a real single-node Slurm (munged + slurmctld + slurmd started by
// tests/slurm/single-node.sh in a temporary directory, on free loopback ports): calibration runs
// as sbatch jobs give the same model as local runs; recomputation jobs run, report progress,
// cancel with scancel, re-attach after a server restart, and carry a failed job's own message.
#include "jobs/slurm.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "annulus/rom/backend.hpp"
#include "annulus/run/checkpoint.hpp"
#include "annulus/scenario/scenario.hpp"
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

// A throw-away cluster for one test process. One at a time on a machine: two single-node clusters
// side by side (ctest -j2) failed to launch their 2-task MPI steps ("task 0 launch failed"), so
// a cluster holds an exclusive lock on a fixed file from start to stop.
class SlurmCluster {
 public:
  explicit SlurmCluster(const std::string& name)
      : lock_(open("/tmp/annulus-slurm-test-cluster.lock", O_CREAT | O_RDWR, 0666)),
        dir_(freshDir(name) / "cluster") {
    if (lock_ >= 0) flock(lock_, LOCK_EX);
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
    if (lock_ >= 0) close(lock_);  // releases the lock
  }
  SlurmCluster(const SlurmCluster&) = delete;
  SlurmCluster& operator=(const SlurmCluster&) = delete;
  bool up() const { return up_; }
  const std::string& output() const { return output_; }
  std::string conf() const { return (dir_ / "slurm.conf").string(); }

 private:
  int lock_ = -1;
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

// The recomputation job script without Slurm: run by /bin/sh with a stand-in `annulus` that logs
// its arguments, it starts the run with a checkpoint interval, resumes when a checkpoint is on
// disk (what a requeued job finds), and starts again when the checkpoint cannot be resumed.
TEST(SlurmBackend, RecomputationScriptCheckpointsAndResumesWhenStartedAgain) {
  const fs::path dir = freshDir("script");
  const fs::path fake = dir / "fake-annulus.sh";
  std::ofstream(fake) << "#!/bin/sh\necho \"$*\" >> " << (dir / "calls.txt").string()
                      << "\ncase \"$*\" in *--resume*) exit ${RESUME_EXIT:-0};; esac\nexit 0\n";
  fs::permissions(fake, fs::perms::owner_all);
  annulus::jobs::RecomputationJobScript j;
  j.annulus = fake.string();
  j.scenarioPath = (dir / "scenario.yaml").string();
  j.outDir = (dir / "out dir").string();  // a space: the script quotes it
  j.fidelity = "as_given";
  j.fluidModel = "two-way";
  j.checkpointWall_s = 30;
  annulus::jobs::writeRecomputationScript((dir / "job.sh").string(), j);
  auto calls = [&] { return readFile(dir / "calls.txt"); };
  int rc = 0;
  runShell((dir / "job.sh").string(), &rc);
  EXPECT_EQ(rc, 0);
  const std::string fresh = "simulate " + j.scenarioPath + " --out " + j.outDir +
                            " --fidelity as_given --fluid-model two-way --checkpoint-wall-s 30\n";
  EXPECT_EQ(calls(), fresh);
  // A checkpoint on disk, as after a requeue: --resume.
  fs::create_directories(dir / "out dir" / "checkpoint");
  std::ofstream(dir / "out dir" / "checkpoint" / "ckpt-000003.r0.bin") << "x";
  fs::remove(dir / "calls.txt");
  const std::string resumed = runShell((dir / "job.sh").string(), &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(calls(), "simulate --resume " + j.outDir + "\n");
  EXPECT_NE(resumed.find("resuming from the checkpoint"), std::string::npos) << resumed;
  // Resume refused (exit 2: another engine version, a changed scenario): removed, started again.
  fs::remove(dir / "calls.txt");
  const std::string again = runShell("RESUME_EXIT=2 " + (dir / "job.sh").string(), &rc);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(calls(), "simulate --resume " + j.outDir + "\n" + fresh);
  EXPECT_FALSE(fs::exists(dir / "out dir" / "checkpoint"));
  EXPECT_NE(again.find("starts again"), std::string::npos) << again;
  // A failed resume (exit 1) is the job's failure, not a fresh start.
  fs::create_directories(dir / "out dir" / "checkpoint");
  std::ofstream(dir / "out dir" / "checkpoint" / "ckpt-000004.r0.bin") << "x";
  fs::remove(dir / "calls.txt");
  runShell("RESUME_EXIT=1 " + (dir / "job.sh").string(), &rc);
  EXPECT_EQ(rc, 1);
  EXPECT_EQ(calls(), "simulate --resume " + j.outDir + "\n");
  // On K tasks both commands run under srun; without an interval there is no resume branch.
  j.tasks = 2;
  const std::string two = annulus::jobs::recomputationScriptText(j);
  EXPECT_NE(two.find("'srun' '--mpi=pmix' '--kill-on-bad-exit=1' '--ntasks=2' "
                     "'--cpus-per-task=1' '" +
                     fake.string() + "' 'simulate' '--resume'"),
            std::string::npos)
      << two;
  j.checkpointWall_s = 0;
  const std::string plain = annulus::jobs::recomputationScriptText(j);
  EXPECT_EQ(plain.find("--resume"), std::string::npos) << plain;
  EXPECT_EQ(plain.find("--checkpoint-wall-s"), std::string::npos) << plain;
  // The calibration array's script: run-backend, under srun on K > 1 tasks.
  const std::string k2 = annulus::jobs::calibrationArrayScriptText("/shared/runs.txt", "annulus",
                                                                   "coupled:fine", 2, 1);
  EXPECT_NE(k2.find("'srun' '--mpi=pmix' '--kill-on-bad-exit=1' '--ntasks=2' '--cpus-per-task=1' "
                    "'annulus' 'run-backend' '--backend' 'coupled:fine'"),
            std::string::npos)
      << k2;
  const std::string k1 =
      annulus::jobs::calibrationArrayScriptText("/shared/runs.txt", "annulus", "analytic", 1, 1);
  EXPECT_EQ(k1.find("srun"), std::string::npos) << k1;
  EXPECT_NE(k1.find("'annulus' 'run-backend' '--backend' 'analytic'"), std::string::npos) << k1;
}

// `annulus calibrate --slurm-tasks K`: K a whole number in [1, 256], only with --executor slurm,
// above 1 only for a coupled backend; each refusal names the flag (exit 2) before any Slurm call.
TEST(SlurmBackend, CalibrateSlurmTasksIsValidated) {
  const fs::path dir = freshDir("tasks-flag");
  const std::string base = std::string(ANNULUS_CLI) + " calibrate " + ANNULUS_SOURCE_DIR +
                           "/tests/fixtures/analytic-calibration.yaml --out " +
                           (dir / "m.json").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" --executor slurm --slurm-tasks 0", "[1, 256]"},
      {" --executor slurm --slurm-tasks 257", "[1, 256]"},
      {" --executor slurm --slurm-tasks 1.5", "whole number"},
      {" --slurm-tasks 2", "only with --executor slurm"},
      {" --executor slurm --slurm-tasks 2", "coupled"}};
  for (const auto& [flags, expected] : cases) {
    int rc = 0;
    const std::string out = runShell(base + flags, &rc);
    EXPECT_EQ(rc, 2) << flags << ": " << out;
    EXPECT_NE(out.find("--slurm-tasks"), std::string::npos) << flags << ": " << out;
    EXPECT_NE(out.find(expected), std::string::npos) << flags << ": " << out;
  }
  EXPECT_FALSE(fs::exists(dir / "m.json"));
}

// A Slurm requeue of a running recomputation (scontrol requeue, as a preempting scheduler or a
// failed node does): the job script finds the run's checkpoint and resumes it, the recomputation
// shows where it resumed, and its figures are those of the same scenario run locally.
TEST(SlurmBackend, RequeuedRecomputationResumesFromItsCheckpoint) {
  SlurmCluster cluster("requeue");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  // About 4 s of one core, 100 output intervals: time to requeue it past half before it ends.
  std::string yaml = dryScenario(4.0, 100);
  {
    const std::string from = "output_interval_s: " + std::to_string(4.0 / 20);
    yaml.replace(yaml.find(from), from.size(), "output_interval_s: 0.04");
  }
  const fs::path dir = freshDir("requeue-server");
  ServerConfig c = slurmServer(dir, cluster);
  c.recomputationCheckpointWall_s = 0.001;  // a checkpoint at every output interval
  Server server(c);
  auto st = stub(server);
  const v1::Recomputation job = submit(*st, yaml);
  const fs::path out = dir / "shared" / "recomputations" / job.name().substr(15) / "out";
  v1::Recomputation r = waitFor(*st, job.name(), 120, [](const v1::Recomputation& j) {
    return j.state() == v1::RECOMPUTATION_STATE_RUNNING && !j.slurm_job_id().empty();
  });
  ASSERT_EQ(r.state(), v1::RECOMPUTATION_STATE_RUNNING) << r.error();
  EXPECT_NE(readFile(out.parent_path() / "job.sh").find("--checkpoint-wall-s"), std::string::npos);
  // Requeued once a checkpoint past half the run is on disk.
  bool pastHalf = false;
  for (int i = 0; i < 60000 && !pastHalf; ++i) {
    if (auto h = annulus::run::newestCheckpointHeader(out))
      pastHalf = 2 * h->outputsDone >= h->outputs && h->outputsDone < h->outputs;
    if (!pastHalf) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(pastHalf) << "no checkpoint past half the run";
  const std::string env = "SLURM_CONF=" + cluster.conf() + " ";
  int rc = 0;
  const std::string requeue = runShell(env + "scontrol requeue " + r.slurm_job_id(), &rc);
  ASSERT_EQ(rc, 0) << requeue;
  // Slurm holds a requeued job back (BeginTime: the credential lifetime, 2 min by default) so
  // that the node has let go of the first start; the test lets it start after 3 s (started in
  // the same second as the revocation, the node would refuse the job's new credential).
  bool pending = false;
  for (int i = 0; i < 100 && !pending; ++i) {
    const std::string show = runShell(env + "scontrol show job -o " + r.slurm_job_id(), &rc);
    pending = show.find("JobState=PENDING") != std::string::npos;
    if (!pending) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(pending) << "the requeued job is not pending";
  std::this_thread::sleep_for(std::chrono::seconds(3));
  const std::string release =
      runShell(env + "scontrol update JobId=" + r.slurm_job_id() + " StartTime=now", &rc);
  ASSERT_EQ(rc, 0) << release;
  const v1::Recomputation done = waitFor(*st, job.name(), 300, terminal);
  ASSERT_EQ(done.state(), v1::RECOMPUTATION_STATE_SUCCEEDED)
      << done.error() << readFile(out.parent_path() / "stderr.txt");
  EXPECT_EQ(done.slurm_job_id(), r.slurm_job_id()) << "the same Slurm job, started again";
  const nlohmann::json summary = nlohmann::json::parse(done.summary_json());
  ASSERT_TRUE(summary.contains("resumed_from")) << readFile(out.parent_path() / "stderr.txt");
  EXPECT_GE(summary["resumed_from"]["fraction"].get<double>(), 0.5);
  EXPECT_LT(summary["resumed_from"]["fraction"].get<double>(), 1.0);
  EXPECT_FALSE(fs::exists(out / "checkpoint")) << "a finished job's checkpoints are removed";
  std::printf("requeued; resumed at %.0f %% (t = %g s)\n",
              100 * summary["resumed_from"]["fraction"].get<double>(),
              summary["resumed_from"]["time_s"].get<double>());
  // The same scenario run locally without interruption: the same figures.
  ServerConfig lc = slurmServer(freshDir("requeue-local"), cluster);
  lc.recomputationExecutor = "local";
  Server localServer(lc);
  auto lst = stub(localServer);
  const v1::Recomputation ljob = submit(*lst, yaml);
  const v1::Recomputation ldone = waitFor(*lst, ljob.name(), 300, terminal);
  ASSERT_EQ(ldone.state(), v1::RECOMPUTATION_STATE_SUCCEEDED) << ldone.error();
  nlohmann::json a = withoutClockAndExecutor(nlohmann::json::parse(ldone.summary_json()));
  nlohmann::json b = withoutClockAndExecutor(summary);
  b.erase("resumed_from");
  EXPECT_GT(a.dump().size(), 1000u);
  EXPECT_EQ(a.dump(), b.dump()) << "a requeued job must give the uninterrupted figures";
}

// `annulus calibrate --executor slurm --slurm-tasks 2`: each run is an array task of 2 Slurm
// tasks running `annulus run-backend` under srun --mpi=pmix, the ranks sharing the run's 2 fluid
// strips; the figures equal those of the same run on one task.
TEST(SlurmBackend, CalibrationRunOnTwoTasksGivesTheOneTaskFigures) {
#ifndef ANNULUS_WITH_MPI
  GTEST_SKIP() << "built without MPI: `annulus run-backend` runs one rank only";
#else
  SlurmCluster cluster("calibrate-mpi");
  ASSERT_TRUE(cluster.up()) << cluster.output();
  const annulus::Scenario s =
      annulus::loadScenarioText(annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR));
  auto runWith = [&](const std::string& name, int tasks, fs::path* runDir) {
    annulus::jobs::SlurmConfig sc;
    sc.sharedDir = (freshDir(name) / "shared").string();
    sc.slurmConf = cluster.conf();
    sc.annulusBinary = ANNULUS_CLI;
    sc.pollInterval_s = 0.1;
    const annulus::jobs::SlurmClient client(sc);
    std::vector<std::string> log;
    annulus::jobs::SlurmExecutor exec(
        client, "coupled:fine", 1, [&](const std::string& l) { log.push_back(l); }, tasks);
    annulus::rom::RunResult result;
    exec.execute({s}, [&](std::size_t, const annulus::rom::RunResult& r) { result = r; });
    *runDir = fs::path(sc.sharedDir) / "calibration" / annulus::scenarioHash(s);
    EXPECT_FALSE(log.empty());
    if (tasks > 1 && !log.empty()) {
      EXPECT_NE(log.front().find("2 MPI tasks each"), std::string::npos) << log.front();
    }
    return result;
  };
  fs::path oneDir, twoDir;
  const annulus::rom::RunResult one = runWith("calibrate-mpi-1", 1, &oneDir);
  const annulus::rom::RunResult two = runWith("calibrate-mpi-2", 2, &twoDir);
  const nlohmann::json a = nlohmann::json::parse(readFile(oneDir / "result.json"));
  const nlohmann::json b = nlohmann::json::parse(readFile(twoDir / "result.json"));
  EXPECT_EQ(a["mpi_ranks"], 1);
  EXPECT_EQ(b["mpi_ranks"], 2) << readFile(twoDir / "stderr.txt");
  EXPECT_NE(readFile(twoDir / "stderr.txt").find("2 MPI ranks share 2 fluid strips"),
            std::string::npos)
      << readFile(twoDir / "stderr.txt");
  EXPECT_NE(one.driveTorque_Nm, 0.0);
  EXPECT_EQ(one.frictionTorque_Nm, two.frictionTorque_Nm);
  EXPECT_EQ(one.driveTorque_Nm, two.driveTorque_Nm);
  EXPECT_EQ(one.deviationAngle_deg, two.deviationAngle_deg);
  EXPECT_EQ(one.contactForce_N, two.contactForce_N);
  EXPECT_EQ(one.sfed_J_per_m, two.sfed_J_per_m);
  EXPECT_EQ(one.tree_J, two.tree_J);
  EXPECT_EQ(one.tree_J_per_m, two.tree_J_per_m);
#endif
}
