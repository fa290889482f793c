// Multi-fidelity calibration (calibrate_levels.hpp): the nested maximin design, the `levels:`
// config, and the two-level pipeline end to end on the analytic test backends (seconds): design
// nested and recorded, runs cached per level and resumed, the artifact's levels, the fine level
// served and closer to the fine backend than the coarse level is.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "annulus/core/error.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/rom/calibrate_levels.hpp"
#include "annulus/rom/doe.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/sha256.hpp"
#include "support/test_helpers.hpp"

namespace annulus::rom {
namespace {

namespace fs = std::filesystem;

const std::string kTwoLevel =
    std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-two-level-calibration.yaml";

double subsetMinDistance(const Eigen::MatrixXd& P, const std::vector<std::size_t>& idx) {
  Eigen::MatrixXd S(static_cast<Eigen::Index>(idx.size()), P.cols());
  for (std::size_t i = 0; i < idx.size(); ++i)
    S.row(static_cast<Eigen::Index>(i)) = P.row(static_cast<Eigen::Index>(idx[i]));
  return minimumDistance(S);
}

TEST(RomCalibrateLevels, NestedMaximinSubsetIsDeterministicAndBeatsRandomSubsets) {
  const Eigen::MatrixXd P = maximinLatinHypercube(80, 8, 20250612);
  const auto a = nestedMaximinSubset(P, 12, 3), b = nestedMaximinSubset(P, 12, 3);
  EXPECT_EQ(a, b);
  ASSERT_EQ(a.size(), 12u);
  EXPECT_EQ(std::set<std::size_t>(a.begin(), a.end()).size(), 12u);  // distinct coarse points
  const double chosen = subsetMinDistance(P, a);
  // Better than every one of 200 seeded random 12-point subsets of the same 80.
  std::mt19937_64 rng(1);
  std::vector<std::size_t> all(80);
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  for (int t = 0; t < 200; ++t) {
    std::shuffle(all.begin(), all.end(), rng);
    EXPECT_GT(chosen, subsetMinDistance(P, {all.begin(), all.begin() + 12}));
  }
  EXPECT_THROW(nestedMaximinSubset(P, 81, 1), std::invalid_argument);
  // Grown later from 12 to 16 runs: the 12 stay.
  const auto grown = nestedMaximinSubset(P, 16, 3, a);
  ASSERT_EQ(grown.size(), 16u);
  for (std::size_t i : a) EXPECT_NE(std::find(grown.begin(), grown.end(), i), grown.end()) << i;
}

TEST(RomCalibrateLevels, UnitCoordinatesInvertTheDesignMapIncludingLogSpacing) {
  const CalibrationConfig c = loadCalibrationConfig(kTwoLevel);
  const Eigen::MatrixXd U = maximinLatinHypercube(16, 7, 2);
  const Eigen::MatrixXd back = unitCoordinates(mapDesign(U, c), c);
  EXPECT_LT((back - U).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(RomCalibrateLevels, ConfigNamesTheLevels) {
  const CalibrationConfig c = loadCalibrationConfig(kTwoLevel);
  EXPECT_EQ(c.coarseLevelName, "coarse");
  EXPECT_EQ(c.backend, "analytic");
  EXPECT_EQ(c.resolutionPreset, "analytic");
  ASSERT_EQ(c.levels.size(), 1u);
  EXPECT_EQ(c.levels[0].name, "fine");
  EXPECT_EQ(c.levels[0].backend, "analytic:fine");
  EXPECT_EQ(c.levels[0].runs, 10);
  EXPECT_EQ(c.levels[0].seed, 7u);  // the design seed
  EXPECT_EQ(fineCacheDir(c, "/tmp/x-runs/"), "/tmp/x-runs-fine");
}

TEST(RomCalibrateLevels, BadLevelsAreNamedWithTheirPath) {
  const fs::path dir = test::freshDir("annulus-levels", "bad");
  std::string text = test::readFile(kTwoLevel);
  const auto swap = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    t.replace(t.find(from), from.size(), to);
    t.replace(t.find("../../models"), 12, std::string(ANNULUS_SOURCE_DIR) + "/models");
    const fs::path p = dir / "c.yaml";
    std::ofstream(p) << t;
    return p.string();
  };
  const auto problemsOf = [](const std::string& path) {
    try {
      loadCalibrationConfig(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(problemsOf(swap("runs: 10", "rusn: 10")).find("levels[1].rusn"), std::string::npos);
  EXPECT_NE(problemsOf(swap("runs: 10", "rusn: 10")).find("did you mean 'runs'"),
            std::string::npos);
  EXPECT_NE(problemsOf(swap("design: nested", "design: random")).find("levels[1].design"),
            std::string::npos);
  EXPECT_NE(problemsOf(swap("runs: 10", "runs: 1.5")).find("levels[1].runs"), std::string::npos);
  // Fewer than 3 fine runs can never be fitted: refused before any run is made.
  const std::string two = problemsOf(swap("runs: 10", "runs: 2"));
  EXPECT_NE(two.find("levels[1].runs"), std::string::npos) << two;
  EXPECT_NE(two.find("[3, 100000]"), std::string::npos) << two;
  EXPECT_EQ(problemsOf(swap("runs: 10", "runs: 3")), "");
  EXPECT_NE(problemsOf(swap("levels:", "backend: structure\nlevels:"))
                .find("differs from levels[0].backend"),
            std::string::npos);
}

struct TwoLevelRun {
  ModelData data;
  CalibrationStats stats;
  FineLevelStats fine;
};

TwoLevelRun calibrateTwoLevel(const CalibrationConfig& c, const std::string& cache) {
  const auto coarse = makeRunBackend(c.backend), fine = makeRunBackend(c.levels[0].backend);
  CalibrationOptions opt;
  opt.cacheDir = cache;
  opt.jobs = 2;
  TwoLevelRun r;
  r.data = calibrateLevels(c, *coarse, *fine, opt, nullptr, &r.stats, &r.fine);
  return r;
}

TEST(RomCalibrateLevels, TwoLevelCalibrationEndToEndOnTheAnalyticBackends) {
  const fs::path dir = test::freshDir("annulus-levels", "e2e");
  const CalibrationConfig c = loadCalibrationConfig(kTwoLevel);
  const std::string cache = (dir / "runs").string();
  const TwoLevelRun first = calibrateTwoLevel(c, cache);
  ASSERT_TRUE(first.data.fine);
  EXPECT_EQ(first.data.schemaVersion, kSchemaVersionMultiFidelity);
  EXPECT_EQ(first.fine.executedRuns, 10);
  const FineLevel& f = *first.data.fine;
  ASSERT_EQ(f.inputs.size(), 10u);
  // Nested: every fine run is one of the coarse runs.
  const auto& coarseHashes = first.data.provenance.scenarioHashes;
  for (const auto& h : f.scenarioHashes)
    EXPECT_NE(std::find(coarseHashes.begin(), coarseHashes.end(), h), coarseHashes.end()) << h;
  EXPECT_TRUE(fs::exists(fs::path(cache + "-fine") / "design.json"));

  // Resumed: nothing runs again, the same design, the same fit.
  const TwoLevelRun second = calibrateTwoLevel(c, cache);
  EXPECT_EQ(second.stats.executedRuns, 0);
  EXPECT_EQ(second.fine.executedRuns, 0);
  EXPECT_EQ(second.fine.cachedRuns, 10);
  EXPECT_EQ(second.data.fine->scenarioHashes, f.scenarioHashes);
  EXPECT_EQ(second.data.fine->outputs[1].cokriging.rho, f.outputs[1].cokriging.rho);

  // --status's plan: both levels done.
  const CalibrationPlan plan = calibrationPlan(c, cache);
  const FineLevelPlan fp = fineLevelPlan(c, plan);
  EXPECT_TRUE(fp.designRecorded);
  ASSERT_EQ(fp.planned.size(), 10u);
  for (const auto& r : fp.planned) EXPECT_TRUE(r.result && r.result->failure.empty());

  // The artifact: levels (coarse first), top-level accuracy = the fine level's; round trip.
  const Model model(first.data);
  const fs::path path = dir / "model.json";
  model.saveFile(path.string());
  const nlohmann::json j = nlohmann::json::parse(test::readFile(path));
  EXPECT_EQ(j["schema_version"], kSchemaVersionMultiFidelity);
  ASSERT_EQ(j["levels"].size(), 2u);
  EXPECT_EQ(j["levels"][0]["name"], "coarse");
  EXPECT_EQ(j["levels"][0]["preset"], "analytic");
  EXPECT_EQ(j["levels"][0]["runs"], 36);
  EXPECT_EQ(j["levels"][1]["preset"], "analytic-fine");
  EXPECT_EQ(j["levels"][1]["runs"], 10);
  for (const char* key : {"loo_q2", "loo_rmse", "coverage_95"}) {
    EXPECT_TRUE(j["levels"][0]["accuracy"]["deviation_angle_deg"].contains(key)) << key;
    EXPECT_EQ(j["accuracy"]["deviation_angle_deg"][key],
              j["levels"][1]["accuracy"]["deviation_angle_deg"][key]);
  }
  const auto loaded = Model::loadFile(path.string());
  ASSERT_TRUE(loaded->multiFidelity());
  EXPECT_EQ(loaded->toJsonText(), model.toJsonText());
  {  // a bad fine-level field is named by its path, even in a resealed file
    nlohmann::json bad = j;
    bad["levels"][1]["outputs"][1]["rho"] = "x";
    bad["levels"][1]["outputs"][2]["delta_hyperparameters"]["signal_variance"] = -1.0;
    bad.erase("checksum");
    bad["checksum"] = {{"algorithm", "sha256"}, {"value", sha256Hex(bad.dump())}};
    try {
      Model::loadText(bad.dump(), "bad.json");
      ADD_FAILURE() << "loaded";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("levels[1].outputs[1].rho"), std::string::npos) << what;
      EXPECT_NE(what.find("levels[1].outputs[2].delta_hyperparameters.signal_variance"),
                std::string::npos)
          << what;
    }
  }

  // Served: the fine level. Against the fine backend at 40 seeded points inside the envelope,
  // the fine level's deviation error is well below the coarse level's (the coarse runs carry the
  // fine backend's 0.75 factor as a bias); the 0.5 bound is this test's.
  const AnalyticBackend truth(true);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(0.05, 0.95);
  double ssFine = 0, ssCoarse = 0;
  for (int i = 0; i < 40; ++i) {
    Eigen::MatrixXd unit(1, 7);
    for (int k = 0; k < 7; ++k) unit(0, k) = u(rng);
    const OperatingPoint p = mapDesign(unit, c)[0];
    const double y = truth.run(applyOperatingPoint(c.baseScenario, p)).deviationAngle_deg;
    const Prediction served = loaded->predict(p), coarse = loaded->predictCoarse(p);
    ASSERT_TRUE(std::isfinite(served.deviationAngle_deg.mean) && served.deviationAngle_deg.std > 0);
    ssFine += std::pow(served.deviationAngle_deg.mean - y, 2);
    ssCoarse += std::pow(coarse.deviationAngle_deg.mean - y, 2);
  }
  EXPECT_LT(std::sqrt(ssFine / 40), 0.5 * std::sqrt(ssCoarse / 40));
  // Cross-validation of the fine level beside the coarse level on the same fine runs.
  EXPECT_LT(f.outputs[1].leaveOneOut.rmse, 0.5 * f.outputs[1].coarseOnFine.rmse);
  EXPECT_NEAR(f.outputs[1].cokriging.rho, 0.75, 0.15);
}

TEST(RomCalibrateLevels, SingleLevelArtifactRejectsLevelsWithoutTheNewSchema) {
  const std::string fixture =
      test::readFile(std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-model.json");
  nlohmann::json j = nlohmann::json::parse(fixture);
  j["levels"] = nlohmann::json::array();
  j.erase("checksum");
  try {
    Model::loadText(j.dump(), "x");
    FAIL() << "loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("levels"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace annulus::rom
