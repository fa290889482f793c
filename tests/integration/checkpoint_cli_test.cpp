// `annulus simulate --checkpoint-interval-s` / `--resume`: a run killed (SIGKILL) after a
// checkpoint and resumed gives the uninterrupted run's summary.json (wall-clock keys aside) and
// files byte for byte; a corrupt newest checkpoint is reported and the one before it used; a
// changed scenario or another engine version is refused (exit 2); also under two MPI ranks.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "annulus/core/binary_io.hpp"
#include "support/test_helpers.hpp"

namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// summary.json without the wall-clock keys (every key ending in wall_time_s).
nlohmann::json withoutClocks(nlohmann::json j) {
  if (j.is_object()) {
    nlohmann::json out = nlohmann::json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string& k = it.key();
      if (k.size() >= 11 && k.compare(k.size() - 11, 11, "wall_time_s") == 0) continue;
      out[k] = withoutClocks(it.value());
    }
    return out;
  }
  if (j.is_array())
    for (auto& v : j) v = withoutClocks(v);
  return j;
}

void expectSameRun(const fs::path& a, const fs::path& b) {
  EXPECT_EQ(withoutClocks(nlohmann::json::parse(slurp(a / "summary.json"))).dump(),
            withoutClocks(nlohmann::json::parse(slurp(b / "summary.json"))).dump());
  for (const char* f :
       {"timeseries.csv", "contact_profile.csv", "strip_profile_mid.csv", "torques.svg"}) {
    const std::string x = slurp(a / f), y = slurp(b / f);
    EXPECT_GT(x.size(), 100u) << f;
    EXPECT_TRUE(x == y) << f << " differs between " << a << " and " << b;
  }
}

class CheckpointCli : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(testing::TempDir()) /
           ("annulus-checkpoint-" +
            std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    // The short vertical two-way run of coupling_cli_test, with four output intervals.
    std::string y = annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
    const std::string from = "output_interval_s: 0.002";
    y.replace(y.find(from), from.size(), "output_interval_s: 0.001");
    std::ofstream(dir_ / "wet.yaml") << y;
  }
  std::string simulate(const fs::path& out, const std::string& extra,
                       const std::string& launcher = "") const {
    return "OMP_NUM_THREADS=1 " + launcher + ANNULUS_CLI + " simulate " +
           (dir_ / "wet.yaml").string() + " --out " + out.string() + " " + extra;
  }
  std::string resume(const fs::path& out, const std::string& log,
                     const std::string& launcher = "") const {
    return "OMP_NUM_THREADS=1 " + launcher + ANNULUS_CLI + " simulate --resume " + out.string() +
           " > " + (dir_ / (log + ".stdout")).string() + " 2> " +
           (dir_ / (log + ".stderr")).string();
  }
  void reference() {
    ASSERT_EQ(
        run(simulate(dir_ / "reference", "> /dev/null 2> " + (dir_ / "reference.stderr").string())),
        0)
        << slurp(dir_ / "reference.stderr");
  }
  fs::path dir_;
};

TEST_F(CheckpointCli, KilledAfterACheckpointResumesToTheUninterruptedRunBitForBit) {
  reference();
  const fs::path out = dir_ / "killed";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = "OMP_NUM_THREADS=1 exec " + std::string(ANNULUS_CLI) + " simulate " +
                            (dir_ / "wet.yaml").string() + " --out " + out.string() +
                            " --checkpoint-interval-s 0.002 > /dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // SIGKILL as soon as the first checkpoint is in place (if the run got further, or even
  // finished, the resume still starts from that checkpoint and must end in the same place).
  const fs::path first = out / "checkpoint" / "ckpt-000001.r0.bin";
  const auto t0 = std::chrono::steady_clock::now();
  while (!fs::exists(first) && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(fs::exists(first));
  std::printf("the run %s\n",
              WIFSIGNALED(status) ? "was killed after its first checkpoint" : "had finished");
  fs::remove(out / "summary.json");
  ASSERT_EQ(run(resume(out, "resume")), 0) << slurp(dir_ / "resume.stderr");
  EXPECT_NE(slurp(dir_ / "resume.stderr").find("resuming from"), std::string::npos);
  expectSameRun(dir_ / "reference", out);
}

TEST_F(CheckpointCli, CorruptNewestCheckpointIsReportedAndThePreviousOneUsed) {
  reference();
  const fs::path out = dir_ / "run";
  ASSERT_EQ(run(simulate(out, "--checkpoint-interval-s 0.001 > /dev/null 2>&1")), 0);
  // Three checkpoints were written (t = 1, 2, 3 ms); the last two are kept.
  const fs::path ck = out / "checkpoint";
  EXPECT_FALSE(fs::exists(ck / "ckpt-000001.r0.bin"));
  ASSERT_TRUE(fs::exists(ck / "ckpt-000002.r0.bin"));
  ASSERT_TRUE(fs::exists(ck / "ckpt-000003.r0.bin"));
  {
    std::fstream f(ck / "ckpt-000003.r0.bin", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(fs::file_size(ck / "ckpt-000003.r0.bin") / 2));
    f.put('\x5a');
  }
  ASSERT_EQ(run(resume(out, "corrupt")), 0) << slurp(dir_ / "corrupt.stderr");
  const std::string err = slurp(dir_ / "corrupt.stderr");
  EXPECT_NE(err.find("ckpt-000003.r0.bin is corrupt or truncated"), std::string::npos) << err;
  EXPECT_NE(err.find("resuming from " + (ck / "ckpt-000002.r0.bin").string()), std::string::npos)
      << err;
  expectSameRun(dir_ / "reference", out);
  // Truncated as well: nothing valid left is an input error (exit 2) that says so.
  fs::resize_file(ck / "ckpt-000002.r0.bin", 100);
  fs::remove(ck / "ckpt-000003.r0.bin");
  EXPECT_EQ(run(resume(out, "none")), 2);
  EXPECT_NE(slurp(dir_ / "none.stderr").find("no valid checkpoint"), std::string::npos)
      << slurp(dir_ / "none.stderr");
}

TEST_F(CheckpointCli, ResumeRefusesAChangedScenarioAndAnotherEngineVersion) {
  const fs::path out = dir_ / "run";
  ASSERT_EQ(run(simulate(out, "--checkpoint-interval-s 0.002 > /dev/null 2>&1")), 0);
  const fs::path file = out / "checkpoint" / "ckpt-000001.r0.bin";
  ASSERT_TRUE(fs::exists(file));
  // Another engine version: the header's version string patched, the checksum made right again.
  const std::string original = slurp(file);
  std::string bytes = original;
  const std::size_t versionAt = 12 + 4 + 8;  // magic, format version, the string's length
  bytes[versionAt] = bytes[versionAt] == '9' ? '8' : '9';
  const std::uint32_t crc = annulus::core::crc32(bytes.data(), bytes.size() - 4);
  std::memcpy(bytes.data() + bytes.size() - 4, &crc, 4);
  std::ofstream(file, std::ios::binary | std::ios::trunc) << bytes;
  EXPECT_EQ(run(resume(out, "version")), 2);
  EXPECT_NE(slurp(dir_ / "version.stderr").find("was written by annulus 9"), std::string::npos)
      << slurp(dir_ / "version.stderr");
  // A changed scenario (the checkpoint as written).
  std::ofstream(file, std::ios::binary | std::ios::trunc) << original;
  std::string y = slurp(dir_ / "wet.yaml");
  const std::string from = "rotary_speed_rpm: 600";
  ASSERT_NE(y.find(from), std::string::npos);
  y.replace(y.find(from), from.size(), "rotary_speed_rpm: 610");
  std::ofstream(dir_ / "wet.yaml") << y;
  EXPECT_EQ(run(resume(out, "changed")), 2);
  EXPECT_NE(slurp(dir_ / "changed.stderr").find("the scenario changed"), std::string::npos)
      << slurp(dir_ / "changed.stderr");
}

TEST_F(CheckpointCli, TwoMpiRanksResumeToTheSerialRunBitForBit) {
#ifndef ANNULUS_WITH_MPI
  GTEST_SKIP() << "built without MPI";
#else
  const std::string mpiexec = ANNULUS_MPIEXEC;
  if (mpiexec.empty() || access(mpiexec.c_str(), X_OK) != 0)
    GTEST_SKIP() << "no MPI launcher at '" << mpiexec << "'";
  reference();
  const std::string launcher =
      mpiexec + " --allow-run-as-root --oversubscribe --bind-to none -np 2 ";
  const fs::path out = dir_ / "mpi";
  ASSERT_EQ(
      run(simulate(out,
                   "--checkpoint-interval-s 0.002 > /dev/null 2> " + (dir_ / "mpi.stderr").string(),
                   launcher)),
      0)
      << slurp(dir_ / "mpi.stderr");
  ASSERT_TRUE(fs::exists(out / "checkpoint" / "ckpt-000001.r0.bin"));
  ASSERT_TRUE(fs::exists(out / "checkpoint" / "ckpt-000001.r1.bin"));
  // Stopped after the checkpoint: what came after it is gone, the resume writes it again.
  fs::remove(out / "summary.json");
  ASSERT_EQ(run(resume(out, "mpi-resume", launcher)), 0) << slurp(dir_ / "mpi-resume.stderr");
  nlohmann::json a =
      withoutClocks(nlohmann::json::parse(slurp(dir_ / "reference" / "summary.json")));
  nlohmann::json b = withoutClocks(nlohmann::json::parse(slurp(out / "summary.json")));
  EXPECT_EQ(b["solver"]["mpi_ranks"], 2);
  a["solver"].erase("mpi_ranks");
  b["solver"].erase("mpi_ranks");
  EXPECT_EQ(a.dump(), b.dump());
  for (const char* f : {"timeseries.csv", "contact_profile.csv", "strip_profile_mid.csv"})
    EXPECT_TRUE(slurp(dir_ / "reference" / f) == slurp(out / f)) << f;
#endif
}

}  // namespace
