// `annulus calibrate` with the local executor checkpoints each coupled run into the cache's
// partial/ (--checkpoint-wall-s): a calibration killed (SIGKILL) in the middle of a run shows the
// run as cut short in --status, and when started again continues it from its checkpoint; every
// cached figure is then that of an uninterrupted calibration, bit for bit, and partial/ is gone.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using annulus::test::readFile;
using annulus::test::runShell;

const std::string kCli = ANNULUS_CLI;

// A 4-run calibration through the coupled backend on the short vertical two-way scenario made
// 20 ms long (20 output intervals), so that a run is long enough to be killed in its middle.
class CalibrateCheckpoint : public testing::Test {
 protected:
  void SetUp() override {
    dir_ = annulus::test::freshDir("annulus-calibrate-checkpoint", "run");
    std::string y = annulus::test::shortVerticalWetScenario(ANNULUS_SOURCE_DIR);
    for (const auto& [from, to] :
         {std::pair<std::string, std::string>{"end_time_s: 0.004", "end_time_s: 0.02"},
          {"output_interval_s: 0.002", "output_interval_s: 0.001"}})
      y.replace(y.find(from), from.size(), to);
    std::ofstream(dir_ / "wet.yaml") << y;
    std::ofstream(dir_ / "calibration.yaml") << R"(name: checkpoint-test
version: 0.1.0
description: "test: four coupled runs"
scenario: wet.yaml
backend: coupled:calibration
design: {method: maximin_lhs, initial_runs: 4, adaptive_runs: 0, adaptive_batch: 1, seed: 3, candidates: 64}
inputs:
  rotary_speed_rpm: [300, 600]
  friction_coefficient: [0.2, 0.4]
surrogate: {kernel: matern52, restarts: 1, max_iterations: 50, cv_folds: 2}
resonance: {bit_blade_count: 5, separation: 0.15, rpm_range: [0, 800], modes: 4}
modal_rom: {elements: 16, basis_modes_per_group: 4}
)";
  }
  std::string calibrate(const std::string& cache, const std::string& extra) const {
    return "export OMP_NUM_THREADS=1; exec " + kCli + " calibrate " +
           (dir_ / "calibration.yaml").string() + " --out " + (dir_ / (cache + ".json")).string() +
           " --cache-dir " + (dir_ / cache).string() + " --jobs 1 " + extra;
  }
  // The cached runs (scenario hash -> figures), their wall times left out.
  std::map<std::string, std::string> cachedFigures(const std::string& cache) const {
    std::map<std::string, std::string> out;
    for (const auto& e : fs::directory_iterator(dir_ / cache)) {
      if (e.path().extension() != ".json") continue;
      nlohmann::json j = nlohmann::json::parse(readFile(e.path()));
      j.erase("wall_time_s");
      out[e.path().stem().string()] = j.dump();
    }
    return out;
  }
  fs::path dir_;
};

TEST_F(CalibrateCheckpoint, KilledCalibrationContinuesItsRunFromTheCheckpointBitForBit) {
  int rc = -1;
  std::string out = runShell(calibrate("reference", "--checkpoint-wall-s 0 2>&1"), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_FALSE(fs::exists(dir_ / "reference" / "partial")) << "no checkpoints were asked for";

  // Killed as soon as a run has written its second checkpoint.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string cmd = calibrate(
        "killed", "--checkpoint-wall-s 0.001 > " + (dir_ / "killed.log").string() + " 2>&1");
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  fs::path cutShort;
  const auto t0 = std::chrono::steady_clock::now();
  int status = 0;
  bool ended = false;
  while (cutShort.empty() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(120)) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      ended = true;
      break;
    }
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir_ / "killed" / "partial", ec))
      if (fs::exists(e.path() / "checkpoint" / "ckpt-000002.r0.bin")) cutShort = e.path();
    if (cutShort.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!ended) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  ASSERT_FALSE(cutShort.empty()) << readFile(dir_ / "killed.log");
  ASSERT_TRUE(WIFSIGNALED(status)) << "the calibration finished before it could be killed";
  const std::string hash = cutShort.filename().string();
  std::printf("killed with run %s checkpointed\n", hash.substr(0, 12).c_str());

  out = runShell(calibrate("killed", "--status"), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("run " + hash.substr(0, 12) + ": checkpoint at"), std::string::npos) << out;
  out = runShell(calibrate("killed", "--status --json"), &rc);
  ASSERT_EQ(rc, 0) << out;
  bool listed = false;
  const nlohmann::json statusJson = nlohmann::json::parse(out);
  for (const auto& r : statusJson["runs"])
    if (r["scenario_hash"] == hash) {
      listed = true;
      EXPECT_EQ(r["status"], "to_run");
      EXPECT_GT(r["checkpoint"]["fraction_done"].get<double>(), 0.0);
      EXPECT_LT(r["checkpoint"]["fraction_done"].get<double>(), 1.0);
    }
  EXPECT_TRUE(listed) << out;

  out = runShell(calibrate("killed", "--checkpoint-wall-s 0.001 2>&1"), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("run " + hash.substr(0, 12) + " continues from its checkpoint at"),
            std::string::npos)
      << out;
  const std::string line = out.substr(out.find("run " + hash.substr(0, 12) + " continues"));
  std::printf("%s\n", line.substr(0, line.find('\n')).c_str());
  EXPECT_TRUE(!fs::exists(dir_ / "killed" / "partial") ||
              fs::is_empty(dir_ / "killed" / "partial"));
  const auto reference = cachedFigures("reference"), resumed = cachedFigures("killed");
  EXPECT_EQ(reference.size(), 4u);
  EXPECT_EQ(reference, resumed);
}

TEST_F(CalibrateCheckpoint, CheckpointWallIsValidated) {
  int rc = -1;
  std::string out = runShell(calibrate("bad", "--checkpoint-wall-s -1 2>&1"), &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--checkpoint-wall-s"), std::string::npos) << out;
  out = runShell(calibrate("bad", "--executor slurm --checkpoint-wall-s 60 2>&1"), &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("local executor"), std::string::npos) << out;
}

}  // namespace
