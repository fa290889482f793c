// `annulus torque-drag` as a user runs it: exit codes, JSON keys (docs/interfaces.md "Well file"),
// the files under --out, the broomstick with measured points, bad input naming the entry.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/test_helpers.hpp"

namespace {

using annulus::test::freshDir;
using annulus::test::readFile;
using annulus::test::runShell;
namespace fs = std::filesystem;

const std::string kCli = ANNULUS_CLI;
const std::string kJWell = ANNULUS_SOURCE_DIR "/models/wells/j-well.yaml";

std::string stdoutOf(const std::string& args, int* rc) {
  return runShell("(" + kCli + " " + args + " 2>/dev/null)", rc);
}

TEST(TorqueDragCli, JsonHasTheContractKeys) {
  int rc = -1;
  const std::string out = stdoutOf("torque-drag " + kJWell + " --json", &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  for (const char* op : {"pick_up", "slack_off", "rotating_off_bottom", "drilling", "sliding",
                         "tripping_rotating"}) {
    ASSERT_TRUE(j["operations"].contains(op)) << op;
    EXPECT_TRUE(j["operations"][op]["hookload_N"].is_number()) << op;
    EXPECT_TRUE(j["operations"][op]["surface_torque_Nm"].is_number()) << op;
    ASSERT_TRUE(j["profiles"].contains(op)) << op;
    const auto& first = j["profiles"][op].front();
    for (const char* k : {"md_m", "tension_N", "torque_Nm", "side_force_N_per_m", "buckling"})
      EXPECT_TRUE(first.contains(k)) << op << " " << k;
    EXPECT_DOUBLE_EQ(j["profiles"][op].back()["md_m"].get<double>(), 3000.0);
  }
  EXPECT_TRUE(j.contains("section"));
  const auto& ops = j["operations"];
  // Friction brackets the free rotating weight; rotating adds torque; drilling adds bit torque.
  EXPECT_GT(ops["pick_up"]["hookload_N"].get<double>(),
            ops["rotating_off_bottom"]["hookload_N"].get<double>());
  EXPECT_LT(ops["slack_off"]["hookload_N"].get<double>(),
            ops["rotating_off_bottom"]["hookload_N"].get<double>());
  EXPECT_GT(ops["drilling"]["surface_torque_Nm"].get<double>(),
            ops["rotating_off_bottom"]["surface_torque_Nm"].get<double>());
  EXPECT_EQ(ops["pick_up"]["surface_torque_Nm"].get<double>(), 0.0);
}

TEST(TorqueDragCli, OutWritesProfilesAndPlots) {
  const fs::path dir = freshDir("td", "out");
  int rc = -1;
  const std::string out = runShell(kCli + " torque-drag " + kJWell + " --out " + dir.string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  for (const char* f : {"torque-drag.json", "profiles.csv", "tension.svg", "torque.svg",
                        "side-force.svg", "vertical-section.svg", "plan-view.svg"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const std::string csv = readFile(dir / "profiles.csv");
  EXPECT_EQ(csv.rfind("operation,md_m,tvd_m,", 0), 0u);
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_NE(readFile(dir / "vertical-section.svg").find("<svg"), std::string::npos);
}

TEST(TorqueDragCli, BroomstickWithMeasuredPoints) {
  const fs::path dir = freshDir("td", "broom");
  std::ofstream(dir / "measured.csv") << "bit_depth_m,pick_up_hookload_N,rotating_torque_Nm\n"
                                         "1500,610000,\n2400,,12000\n";
  int rc = -1;
  const std::string out =
      stdoutOf("torque-drag " + kJWell + " --broomstick --friction 0.1,0.2,0.3 --depths " +
                   "500:3000:500 --json --measured " + (dir / "measured.csv").string() + " --out " +
                   dir.string(),
               &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["points"].size(), 6u * 3u);
  EXPECT_EQ(j["measured_points"].get<int>(), 2);
  // At one depth, more friction: more pick-up, less slack-off, the same rotating weight.
  const auto& p = j["points"];
  EXPECT_LT(p[15]["pick_up_hookload_N"].get<double>(), p[16]["pick_up_hookload_N"].get<double>());
  EXPECT_GT(p[15]["slack_off_hookload_N"].get<double>(),
            p[16]["slack_off_hookload_N"].get<double>());
  EXPECT_NEAR(p[15]["rotating_hookload_N"].get<double>(),
              p[16]["rotating_hookload_N"].get<double>(), 1e-6);
  EXPECT_TRUE(fs::exists(dir / "broomstick.csv"));
  EXPECT_NE(readFile(dir / "broomstick-hookload.svg").find("measured pick-up"), std::string::npos);
  EXPECT_NE(readFile(dir / "broomstick-torque.svg").find("measured rotating torque"),
            std::string::npos);
}

TEST(TorqueDragCli, ModelGivesTheSlimHoleSectionItsTorque) {
  int rc = -1;
  const std::string out = stdoutOf(std::string("torque-drag ") + ANNULUS_SOURCE_DIR +
                                       "/models/wells/slimhole-horizontal.yaml --json --model " +
                                       ANNULUS_SOURCE_DIR "/models/slimhole-76mm/model.json",
                                   &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  ASSERT_EQ(j["section"]["intervals"].size(), 2u) << j["section"].dump();
  const auto& iv = j["section"]["intervals"][0];
  EXPECT_EQ(iv["operation"], "rotating_off_bottom");
  EXPECT_DOUBLE_EQ(iv["top_md_m"].get<double>(), 750.0);
  EXPECT_GT(iv["friction_torque_Nm"]["std"].get<double>(), 0.0);
  EXPECT_NEAR(iv["surface_torque_Nm"].get<double>(),
              j["operations"]["rotating_off_bottom"]["surface_torque_Nm"].get<double>(), 1e-9);
  EXPECT_NEAR(
      iv["soft_string_torque_Nm"].get<double>() + iv["friction_torque_Nm"]["mean"].get<double>(),
      iv["surface_torque_Nm"].get<double>(), 1e-9);
}

// Figures from the broomstick at mu 0.3 (every hole section) calibrate back to 0.3.
TEST(TorqueDragCli, CalibrateRecoversTheBroomsticksFriction) {
  const fs::path dir = freshDir("td", "cal");
  int rc = -1;
  const auto b = nlohmann::json::parse(stdoutOf(
      "torque-drag " + kJWell + " --broomstick --friction 0.3 --depths 2000:3000:500 --json", &rc));
  ASSERT_EQ(rc, 0);
  std::ofstream csv(dir / "m.csv");
  csv.precision(17);
  csv << "bit_depth_m,pick_up_hookload_N,slack_off_hookload_N,rotating_torque_Nm\n";
  for (const auto& p : b["points"])
    csv << p["bit_depth_m"].get<double>() << "," << p["pick_up_hookload_N"].get<double>() << ","
        << p["slack_off_hookload_N"].get<double>() << "," << p["rotating_torque_Nm"].get<double>()
        << "\n";
  csv.close();
  const std::string out =
      stdoutOf("torque-drag " + kJWell + " --json --calibrate " + (dir / "m.csv").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_NEAR(j["calibration"]["cased_friction"].get<double>(), 0.3, 1e-5);
  EXPECT_NEAR(j["calibration"]["open_friction"].get<double>(), 0.3, 1e-5);
  EXPECT_TRUE(j["calibration"]["open_friction_sigma"].is_number());
  EXPECT_EQ(j["friction_log"].size(), 3u);
}

TEST(TorqueDragCli, BadInputExitsTwoNamingTheEntry) {
  const fs::path dir = freshDir("td", "bad");
  std::string well = readFile(kJWell);
  well.replace(well.find("[1600, 60, 45]"), 14, "[900, 60, 45]");
  std::ofstream(dir / "bad.yaml") << well;
  int rc = -1;
  std::string out = runShell(kCli + " torque-drag " + (dir / "bad.yaml").string(), &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("well.survey_md_inc_azi[2].md_m"), std::string::npos) << out;
  out = runShell(kCli + " torque-drag " + kJWell + " --broomstick --depths 100:9000:100", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--depths"), std::string::npos) << out;
  out = runShell(kCli + " torque-drag " + kJWell + " --broomstick --friction 0.1,x", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("--friction"), std::string::npos) << out;
  std::ofstream(dir / "m.csv") << "bit_depth_m,hookload\n100,5\n";
  out = runShell(
      kCli + " torque-drag " + kJWell + " --broomstick --measured " + (dir / "m.csv").string(),
      &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("hookload"), std::string::npos) << out;
  out = runShell(kCli + " torque-drag " + (dir / "missing.yaml").string(), &rc);
  EXPECT_EQ(rc, 2) << out;
  out = runShell(kCli + " torque-drag --help", &rc);
  EXPECT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("--broomstick"), std::string::npos) << out;
}

}  // namespace
