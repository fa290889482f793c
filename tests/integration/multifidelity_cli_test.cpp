// `annulus calibrate` with `levels:` (docs/multi-fidelity.md) on the analytic test backends: the
// two-level model is written, `--status` shows both levels, `predict` serves the fine level,
// `model-report` plots coarse vs fine, and a bad level key is exit code 2 naming its path.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "support/test_helpers.hpp"

namespace {

namespace fs = std::filesystem;
using annulus::test::readFile;
using annulus::test::runShell;

const std::string kCli = ANNULUS_CLI;
const std::string kConfig =
    std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-two-level-calibration.yaml";

TEST(MultiFidelityCli, CalibrateStatusPredictAndReportServeTheFineLevel) {
  const fs::path dir = annulus::test::freshDir("annulus-mf-cli", "e2e");
  const std::string cache = " --cache-dir " + (dir / "runs").string();
  int rc = -1;
  std::string out = runShell(kCli + " calibrate " + kConfig + " --status --json" + cache, &rc);
  ASSERT_EQ(rc, 0) << out;
  nlohmann::json status = nlohmann::json::parse(out);
  ASSERT_EQ(status["levels"].size(), 2u);
  EXPECT_EQ(status["levels"][1]["design"], "to_choose");  // the coarse level is not run yet
  EXPECT_EQ(status["levels"][1]["to_run"], 10);

  const std::string model = (dir / "model.json").string();
  out = runShell(kCli + " calibrate " + kConfig + " --out " + model + cache + " --jobs 2", &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_NE(out.find("level 'fine' (served; 10 runs)"), std::string::npos) << out;

  out = runShell(kCli + " calibrate " + kConfig + " --status --json" + cache, &rc);
  ASSERT_EQ(rc, 0) << out;
  status = nlohmann::json::parse(out);
  EXPECT_EQ(status["levels"][1]["design"], "recorded");
  EXPECT_EQ(status["levels"][1]["done"], 10);
  EXPECT_EQ(status["levels"][1]["planned_runs"].size(), 10u);
  out = runShell(kCli + " calibrate " + kConfig + " --status" + cache, &rc);
  EXPECT_NE(out.find("level 'fine': backend analytic:fine"), std::string::npos) << out;

  // predict serves the fine level: the artifact's fine prediction, not its coarse one.
  out = runShell(kCli + " predict --model " + model +
                     " --set rotary_speed_rpm=600 --set feed_force_N=10000 --json",
                 &rc);
  ASSERT_EQ(rc, 0) << out;
  const double served = nlohmann::json::parse(out)["deviation_angle_deg"]["mean"].get<double>();
  const auto m = annulus::rom::Model::loadFile(model);
  annulus::OperatingPoint p = annulus::rom::operatingPointOf(m->data().baseScenario);
  p.rotarySpeed_rpm = 600;
  p.feedForce_N = 10000;
  EXPECT_NEAR(served, m->predict(p).deviationAngle_deg.mean, 1e-9 * (1 + std::abs(served)));
  EXPECT_GT(std::abs(served - m->predictCoarse(p).deviationAngle_deg.mean), 0.5);

  out = runShell(kCli + " model-report " + model + " --out " + (dir / "report").string(), &rc);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(fs::exists(dir / "report" / "levels_deviation_angle_deg.svg"));
  EXPECT_NE(readFile(dir / "report" / "report.md").find("## Levels: coarse and fine (served)"),
            std::string::npos);
}

TEST(MultiFidelityCli, BadLevelKeyIsExitCode2NamingThePath) {
  const fs::path dir = annulus::test::freshDir("annulus-mf-cli", "bad");
  std::string text = readFile(kConfig);
  text.replace(text.find("runs: 10"), 8, "rnus: 10");
  text.replace(text.find("../../models"), 12, std::string(ANNULUS_SOURCE_DIR) + "/models");
  std::ofstream(dir / "c.yaml") << text;
  int rc = -1;
  const std::string out =
      runShell(kCli + " calibrate " + (dir / "c.yaml").string() + " --status", &rc);
  EXPECT_EQ(rc, 2) << out;
  EXPECT_NE(out.find("levels[1].rnus"), std::string::npos) << out;
}

}  // namespace
