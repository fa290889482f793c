// `annulus sweep`: a sweep file checked whole before anything runs, --list, a small real sweep
// (files, physics trend), resuming, a failing point, and the shipped sweep files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_helpers.hpp"

namespace fs = std::filesystem;
using annulus::test::freshDir;
using annulus::test::readFile;
using annulus::test::runShell;

namespace {

const std::string kBase = std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/sweep-base.yaml";

// A sweep file over the dry test base: `body` holds the keys after name and base.
fs::path writeSweep(const fs::path& dir, const std::string& file, const std::string& body) {
  const fs::path p = dir / file;
  std::ofstream(p) << "name: test-sweep\nbase: " << kBase << "\n" << body;
  return p;
}

std::string sweep(const std::string& args, int* rc) {
  return runShell(std::string(ANNULUS_CLI) + " sweep " + args, rc);
}

int countOf(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size()))
    ++n;
  return n;
}

bool anyPointDir(const fs::path& dir) {
  if (!fs::exists(dir)) return false;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("point-", 0) == 0) return true;
  return false;
}

}  // namespace

TEST(SweepCli, BadSweepFilesExit2NamingTheFieldAndValueBeforeAnyRun) {
  const fs::path dir = freshDir("annulus-sweep", "bad");
  struct Case {
    std::string body;
    std::vector<std::string> expected;  // each must be in the message
  };
  const std::vector<Case> cases = {
      // A misspelt key: reported with the known keys, and the missing key it stood for.
      {"key: friction_coefficient\nvaluez: [0.1, 0.2]\n",
       {"valuez: unknown key", "known keys of a sweep file", "values: required key is missing"}},
      // Not a number in the list, and not a list at all.
      {"key: friction_coefficient\nvalues: [0.1, fast]\n", {"values[1]", "'fast' is not a number"}},
      {"key: friction_coefficient\nvalues: 0.1\n", {"values: expected a non-empty list", "'0.1'"}},
      {"key: friction_coefficient\nvalues: []\n",
       {"values: expected a non-empty list", "an empty list"}},
      {"key: friction_coefficient\nvalues: [0.1, .inf]\n", {"values[1]", "'.inf' is not a number"}},
      // Not an operating-point key: the closest one is suggested.
      {"key: rotary_speed\nvalues: [100]\n",
       {"key: value 'rotary_speed'", "did you mean 'rotary_speed_rpm'"}},
      {"key: friction_coefficient\nvalues: [0.1]\nmode: simulat\n",
       {"mode: value 'simulat'", "simulate | modal"}},
      // A point outside the scenario's own range, found by re-validating each point's scenario.
      {"key: rotary_speed_rpm\nvalues: [100, -5, 200]\n",
       {"values[1]", "rotary_speed_rpm=-5", "operation.rotary_speed_rpm",
        "value -5 is out of range", "[0, 3000]"}},
      // A fluid key on a dry base: once, under `key`.
      {"key: flow_rate_L_min\nvalues: [30, 70]\n", {"key: flow_rate_L_min", "no fluid block"}},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const fs::path file = writeSweep(dir, "bad-" + std::to_string(i) + ".yaml", cases[i].body);
    int rc = -1;
    const std::string out = sweep(file.string() + " --out " + (dir / "out").string(), &rc);
    EXPECT_EQ(rc, 2) << cases[i].body << out;
    for (const auto& e : cases[i].expected)
      EXPECT_NE(out.find(e), std::string::npos) << "'" << e << "' in:\n" << out;
    EXPECT_EQ(countOf(out, "no fluid block"), i + 1 == cases.size() ? 1 : 0) << out;
  }
  // The base file: missing, relative to the sweep file's folder.
  std::ofstream(dir / "no-base.yaml")
      << "name: x\nbase: ../nowhere/base.yaml\nkey: feed_force_N\nvalues: [0]\n";
  int rc = -1;
  const std::string out = sweep((dir / "no-base.yaml").string() + " --list", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("base: value '../nowhere/base.yaml' names no scenario file"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find((dir.parent_path() / "nowhere/base.yaml").string()), std::string::npos) << out;
  EXPECT_FALSE(anyPointDir(dir / "out")) << "a point ran although the file was bad";
}

TEST(SweepCli, ListPrintsEachPointAndItsCommandAndRunsNothing) {
  const fs::path dir = freshDir("annulus-sweep", "list");
  fs::copy_file(kBase, dir / "base.yaml");
  std::ofstream(dir / "feed.yaml")
      << "name: feed\nbase: base.yaml\nkey: feed_force_N\nvalues: [0, 7500, 15000]\n"
         "study: \"contact force +8.4 % at 15 kN vs 0\"\n";
  int rc = -1;
  const std::string out = sweep((dir / "feed.yaml").string() + " --list --out " +
                                    (dir / "out").string() + " --fidelity calibration",
                                &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_EQ(countOf(out, "\n  point-"), 3) << out;
  for (const char* v : {"point-01-0 ", "point-02-7500 ", "point-03-15000 "})
    EXPECT_NE(out.find(v), std::string::npos) << v;
  EXPECT_NE(
      out.find("simulate " + (dir / "base.yaml").string() + " --set feed_force_N=7500 --out " +
               (dir / "out/point-02-7500").string() + " --fidelity calibration"),
      std::string::npos)
      << out;
  EXPECT_NE(out.find("study: contact force +8.4 % at 15 kN vs 0"), std::string::npos) << out;
  EXPECT_EQ(countOf(out, "[to run]"), 3) << out;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Friction torque of a string lying on the low side grows with the friction coefficient
// (soft-string T = mu w_b L R2, docs/physics.md sec. 7): a trend, not a number.
TEST(SweepCli, SmallRealSweepWritesJsonCsvPlotsWithTheFrictionTrend) {
  const fs::path dir = freshDir("annulus-sweep", "run");
  const fs::path file =
      writeSweep(dir, "friction.yaml", "key: friction_coefficient\nvalues: [0.1, 0.4]\n");
  int rc = -1;
  const std::string out =
      sweep(file.string() + " --out " + (dir / "out").string() + " --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("[2/2 done, 0 failed"), std::string::npos) << out;
  EXPECT_NE(out.find("ETA"), std::string::npos) << out;
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/sweep.json"));
  EXPECT_EQ(j["sweep"], "test-sweep");
  EXPECT_EQ(j["key"], "friction_coefficient");
  EXPECT_EQ(j["values"], nlohmann::json({0.1, 0.4}));
  ASSERT_EQ(j["points"].size(), 2u);
  for (const auto& p : j["points"]) {
    EXPECT_EQ(p["status"], "ok") << p.dump();
    EXPECT_GT(p["wall_s"].get<double>(), 0.0);
    EXPECT_GT(p["results"]["contact_force_N_mean"].get<double>(), 0.0);
    EXPECT_GT(p["results"]["kinetic_energy_J_max"].get<double>(), 0.0);
    EXPECT_TRUE(p["results"]["coupling_mean_iterations_per_step"].is_null())
        << "a dry run has no coupling";
    EXPECT_TRUE(fs::exists(dir / "out" / p["dir"].get<std::string>() / "summary.json"));
    EXPECT_TRUE(fs::exists(dir / "out" / p["dir"].get<std::string>() / "stderr.log"));
  }
  const double t1 = j["points"][0]["results"]["friction_torque_Nm_mean"].get<double>();
  const double t4 = j["points"][1]["results"]["friction_torque_Nm_mean"].get<double>();
  EXPECT_GT(t1, 0.0);
  EXPECT_GT(t4, 2.0 * t1) << "friction torque at mu 0.4 against 0.1";

  const std::string csv = readFile(dir / "out/sweep.csv");
  EXPECT_EQ(countOf(csv, "\n"), 3) << csv;
  EXPECT_EQ(csv.rfind("point,friction_coefficient,status_ok,wall_s,friction_torque_Nm_mean,", 0),
            0u)
      << csv;
  EXPECT_NE(csv.find("\n2,0.4,1,"), std::string::npos) << csv;
  for (const char* q : {"friction_torque_Nm_mean", "drive_torque_Nm_mean", "contact_force_N_mean",
                        "deviation_angle_deg_mean", "lateral_displacement_m_mean", "sfed_J_per_m",
                        "tree_J", "kinetic_energy_J_max"}) {
    const fs::path svg = dir / "out" / (std::string(q) + ".svg");
    ASSERT_TRUE(fs::exists(svg)) << q;
    EXPECT_NE(readFile(svg).find("<svg"), std::string::npos) << q;
  }
  EXPECT_FALSE(fs::exists(dir / "out/coupling_mean_iterations_per_step.svg"))
      << "no values, no plot";
}

TEST(SweepCli, RerunResumesFinishedPointsAndRunsOnlyTheRest) {
  const fs::path dir = freshDir("annulus-sweep", "resume");
  const fs::path file = writeSweep(dir, "speed.yaml", "key: rotary_speed_rpm\nvalues: [60, 120]\n");
  const std::string args = file.string() + " --out " + (dir / "out").string();
  int rc = -1;
  std::string out = sweep(args, &rc);
  ASSERT_EQ(rc, 0) << out;
  const fs::path s1 = dir / "out/point-01-60/summary.json",
                 s2 = dir / "out/point-02-120/summary.json";
  ASSERT_TRUE(fs::exists(s1) && fs::exists(s2)) << out;
  const auto firstTime = fs::last_write_time(s1);
  // As after a sweep killed during its second point.
  fs::remove(s2);
  out = sweep(args, &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("point 1 rotary_speed_rpm=60 already done"), std::string::npos) << out;
  EXPECT_EQ(countOf(out, "already done"), 1) << out;
  EXPECT_NE(out.find("point 2 rotary_speed_rpm=120 started"), std::string::npos) << out;
  EXPECT_EQ(fs::last_write_time(s1), firstTime) << "the finished point was run again";
  EXPECT_TRUE(fs::exists(s2));
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/sweep.json"));
  EXPECT_EQ(j["points"][0]["status"], "resumed");
  EXPECT_EQ(j["points"][1]["status"], "ok");
  EXPECT_TRUE(j["points"][0]["results"]["friction_torque_Nm_mean"].is_number());
  // A summary.json of another scenario in a point's folder is no reason to skip it.
  std::string other = readFile(s1);
  other.replace(other.find("\"scenario_hash\""), 15, "\"scenario_hash_was\"");
  std::ofstream(s1) << other;
  out = sweep(args + " --list", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("point-01-60  rotary_speed_rpm=60  [to run]"), std::string::npos) << out;
  EXPECT_NE(out.find("point-02-120  rotary_speed_rpm=120  [done (resumable)]"), std::string::npos)
      << out;
}

TEST(SweepCli, FailingPointIsRecordedAndTheOthersStillRun) {
  const fs::path dir = freshDir("annulus-sweep", "fail");
  const fs::path file = writeSweep(dir, "feed.yaml", "key: feed_force_N\nvalues: [0, 500, 1000]\n");
  // The middle point cannot write its time series (a folder is in the way): `simulate` fails.
  fs::create_directories(dir / "out/point-02-500/timeseries.csv");
  int rc = -1;
  const std::string out = sweep(file.string() + " --out " + (dir / "out").string(), &rc);
  EXPECT_EQ(rc, 1) << out;
  EXPECT_NE(out.find("[3/3 done, 1 failed"), std::string::npos) << out;
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/sweep.json"));
  ASSERT_EQ(j["points"].size(), 3u);
  EXPECT_EQ(j["failed"], 1);
  EXPECT_EQ(j["points"][0]["status"], "ok");
  EXPECT_EQ(j["points"][1]["status"], "failed");
  EXPECT_EQ(j["points"][2]["status"], "ok");
  const std::string err = j["points"][1]["error"].get<std::string>();
  EXPECT_EQ(err.rfind("exit 1: error: ", 0), 0u) << err;
  EXPECT_NE(err.find("timeseries.csv"), std::string::npos) << err;
  EXPECT_NE(out.find(err), std::string::npos) << "the failure is reported as it happens";
  const std::string csv = readFile(dir / "out/sweep.csv");
  EXPECT_NE(csv.find("\n2,500,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n3,1000,1,"), std::string::npos) << csv;
}

TEST(SweepCli, ModalSweepRecordsTheFrequenciesOfEachPoint) {
  const fs::path dir = freshDir("annulus-sweep", "modal");
  const fs::path file =
      writeSweep(dir, "feed-modal.yaml", "key: feed_force_N\nvalues: [0, 2000]\nmode: modal\n");
  int rc = -1;
  std::string out =
      sweep(file.string() + " --out " + (dir / "out").string() + " --fidelity fine", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--fidelity: applies to simulate sweeps"), std::string::npos) << out;
  out = sweep(file.string() + " --out " + (dir / "out").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  const nlohmann::json j = nlohmann::json::parse(readFile(dir / "out/sweep.json"));
  ASSERT_EQ(j["points"].size(), 2u);
  // Dry base: the dry frequencies; compression (feed) lowers the lowest lateral mode.
  const auto& r0 = j["points"][0]["results"];
  const auto& r1 = j["points"][1]["results"];
  ASSERT_TRUE(r0.contains("mode_1_dry_Hz")) << r0.dump();
  EXPECT_GE(r0.size(), 2u);
  EXPECT_GT(r0["mode_1_dry_Hz"].get<double>(), 0.0);
  EXPECT_LT(r1["mode_1_dry_Hz"].get<double>(), r0["mode_1_dry_Hz"].get<double>());
  EXPECT_TRUE(fs::exists(dir / "out/mode_1_dry_Hz.svg"));
  EXPECT_TRUE(fs::exists(dir / "out/point-01-0/modal.json"));
}

TEST(SweepCli, EveryShippedSweepFileLists) {
  const fs::path sweeps = fs::path(ANNULUS_SOURCE_DIR) / "models/scenarios/sweeps";
  int files = 0;
  for (const auto& e : fs::directory_iterator(sweeps)) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    int rc = -1;
    const std::string out = sweep(e.path().string() + " --list", &rc);
    EXPECT_EQ(rc, 0) << e.path() << "\n" << out;
    EXPECT_GE(countOf(out, "\n  point-"), 3) << e.path() << "\n" << out;
    EXPECT_NE(out.find("study: "), std::string::npos) << e.path();
  }
  EXPECT_GE(files, 8);
}
