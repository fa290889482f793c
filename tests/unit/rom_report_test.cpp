// The accuracy report recomputes the leave-one-out predictions from the artifact: they must give
// the CV figures stored at calibration (same Q2, RMSE, coverage), and the report files must hold
// one point and one interval per training run.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "annulus/rom/model.hpp"
#include "annulus/rom/report.hpp"

namespace fs = std::filesystem;
using namespace annulus::rom;

namespace {
const std::string kFixture =
    std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-model.json";

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}
}  // namespace

TEST(RomReport, LeaveOneOutPredictionsReproduceTheStoredCvFigures) {
  const auto m = Model::loadFile(kFixture);
  for (int k = 0; k < static_cast<int>(m->data().outputs.size()); ++k) {
    const auto loo = leaveOneOutPredictions(*m, k);
    ASSERT_EQ(loo.size(), m->data().trainingInputs.size());
    Eigen::VectorXd y(loo.size()), yhat(loo.size()), sd(loo.size());
    for (std::size_t i = 0; i < loo.size(); ++i) {
      y(static_cast<Eigen::Index>(i)) = loo[i].computed;
      yhat(static_cast<Eigen::Index>(i)) = loo[i].predicted;
      sd(static_cast<Eigen::Index>(i)) = loo[i].std;
    }
    const auto& stored = m->data().outputs[static_cast<std::size_t>(k)].leaveOneOut;
    const double ss = (y.array() - y.mean()).square().sum();
    const double q2 = 1.0 - (y - yhat).squaredNorm() / ss;
    const double rmse = std::sqrt((y - yhat).squaredNorm() / static_cast<double>(y.size()));
    EXPECT_NEAR(q2, stored.q2, 1e-6) << m->data().outputs[static_cast<std::size_t>(k)].name;
    EXPECT_NEAR(rmse, stored.rmse, 1e-6 * std::max(1.0, stored.rmse));
    int inside = 0;
    for (std::size_t i = 0; i < loo.size(); ++i)
      inside += std::abs(loo[i].computed - loo[i].predicted) <= 1.96 * loo[i].std;
    EXPECT_NEAR(static_cast<double>(inside) / static_cast<double>(loo.size()), stored.coverage95,
                1.0 / loo.size() + 1e-9);
  }
}

TEST(RomReport, WritesTheCvTableAndOneParityPlotPerOutput) {
  const auto m = Model::loadFile(kFixture);
  const fs::path dir = fs::path(testing::TempDir()) / "annulus-rom-report";
  fs::remove_all(dir);
  const std::string text = writeAccuracyReport(*m, dir.string());
  EXPECT_EQ(readFile(dir / "report.md"), text);
  const std::size_t runs = m->data().trainingInputs.size();
  for (const auto& o : m->data().outputs) {
    EXPECT_NE(text.find("| " + o.name + " | "), std::string::npos) << o.name;
    EXPECT_NE(text.find("parity_" + o.name + ".svg"), std::string::npos);
    const std::string svg = readFile(dir / ("parity_" + o.name + ".svg"));
    EXPECT_EQ(count(svg, "<circle cx"), static_cast<int>(runs) + 1)
        << "one per run, one in the legend";
    EXPECT_GE(count(svg, "<line x1"), static_cast<int>(runs)) << "an interval per run";
    const std::string csv = readFile(dir / ("loo_" + o.name + ".csv"));
    EXPECT_EQ(count(csv, "\n"), static_cast<int>(runs) + 1);
  }
}
