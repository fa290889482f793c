// Resonance risk (15% rule, levels, safe windows) and the calibration pipeline (resume, CLI).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "annulus/rom/backend.hpp"
#include "annulus/rom/calibrate.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/parameters_from_scenario.hpp"
#include "annulus/rom/report.hpp"
#include "annulus/rom/resonance.hpp"

namespace {

using namespace annulus;
using namespace annulus::rom;

ResonanceSettings settings() {
  ResonanceSettings s;
  s.bitBladeCount = 5;
  s.separation = 0.15;
  s.rpmRangeLo = 0;
  s.rpmRangeHi = 800;
  s.holeDiameter_m = 0.076;
  s.pipeDiameter_m = 0.071;  // backward whirl order 71 / 5 = 14.2
  return s;
}

TEST(RomResonance, LevelsAtChosenRpmFollowTheFifteenPercentRule) {
  const NaturalMode modes[] = {{5.0, "lateral"}};  // one mode at 5 Hz = 300 rpm at 1x
  const ResonanceSettings s = settings();
  // On the mode at 1x: HIGH, score 1.
  ResonanceRisk r = resonanceRisk(300, modes, 1, s);
  EXPECT_EQ(r.level, RiskLevel::High);
  EXPECT_NEAR(r.score, 1.0, 1e-12);
  EXPECT_EQ(r.nearestMode, 1);
  EXPECT_EQ(r.nearestExcitation, "1x");
  // 10% away (330 rpm): inside 15%, outside 7.5% -> MODERATE.
  r = resonanceRisk(330, modes, 1, s);
  EXPECT_EQ(r.level, RiskLevel::Moderate);
  EXPECT_NEAR(r.margin, 0.10, 1e-12);
  // 2x excitation of the same mode: 150 rpm -> HIGH with "2x".
  r = resonanceRisk(150, modes, 1, s);
  EXPECT_EQ(r.level, RiskLevel::High);
  EXPECT_EQ(r.nearestExcitation, "2x");
  // Bit blades: 60 rpm x 5 = 5 Hz.
  r = resonanceRisk(60, modes, 1, s);
  EXPECT_EQ(r.nearestExcitation, "bit_blades");
  EXPECT_EQ(r.level, RiskLevel::High);
  // Backward whirl: 5 Hz / 14.2 * 60 = 21.13 rpm.
  r = resonanceRisk(60.0 * 5.0 / 14.2, modes, 1, s);
  EXPECT_EQ(r.nearestExcitation, "backward_whirl");
  EXPECT_NEAR(r.margin, 0.0, 1e-12);
  // 450 rpm: 1x is 50% above, 2x is 200% above -> LOW, score 0.
  r = resonanceRisk(450, modes, 1, s);
  EXPECT_EQ(r.level, RiskLevel::Low);
  EXPECT_EQ(r.score, 0.0);
  // 0 rpm excites nothing.
  r = resonanceRisk(0, modes, 1, s);
  EXPECT_EQ(r.level, RiskLevel::Low);
  EXPECT_EQ(r.nearestMode, 0);
}

TEST(RomResonance, SafeWindowsAreTheRangeMinusEveryBand) {
  const NaturalMode modes[] = {{5.0, "lateral"}};
  const std::vector<RpmWindow> w = safeRpmWindows(modes, 1, settings());
  // Bands (rpm): whirl 21.13 +/-15%, blades 60, 2x 150, 1x 300, each +/- 15%.
  const double centres[] = {300.0 / 14.2, 60.0, 150.0, 300.0};
  ASSERT_EQ(w.size(), 5u);
  EXPECT_DOUBLE_EQ(w[0].from_rpm, 0.0);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(w[i].to_rpm, 0.85 * centres[i], 1e-9);
    EXPECT_NEAR(w[i + 1].from_rpm, 1.15 * centres[i], 1e-9);
  }
  EXPECT_DOUBLE_EQ(w[4].to_rpm, 800.0);
  // Every window's midpoint is LOW or MODERATE-free: at least 15% from every excitation.
  for (const RpmWindow& x : w) {
    const ResonanceRisk r = resonanceRisk(0.5 * (x.from_rpm + x.to_rpm), modes, 1, settings());
    EXPECT_GE(r.margin, 0.15 - 1e-12);
  }
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh scratch directory and an analytic-backend calibration config written into it: the
// benchmark scenario, then `body` (design, inputs, surrogate keys).
CalibrationConfig scratchConfig(const std::filesystem::path& dir, const std::string& name,
                                const std::string& body) {
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string cfgPath = (dir / "cal.yaml").string();
  std::ofstream(cfgPath) << "name: " << name << "\nscenario: " << ANNULUS_SOURCE_DIR
                         << "/models/scenarios/paper-benchmark.yaml\nbackend: analytic\n"
                         << body;
  return loadCalibrationConfig(cfgPath);
}

TEST(RomCalibrate, ResumesFromTheRunCacheWithIdenticalResult) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "annulus_rom_calibrate_resume";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cfgPath = (dir / "cal.yaml").string();
  {
    std::ofstream cfg(cfgPath);
    cfg << "name: resume-test\nscenario: " << ANNULUS_SOURCE_DIR
        << "/models/scenarios/paper-benchmark.yaml\n"
        << "backend: analytic\ndesign: {method: sobol, initial_runs: 12, adaptive_runs: 4, "
           "adaptive_batch: 2, "
           "seed: 3, candidates: 64}\n"
        << "inputs: {rotary_speed_rpm: [200, 700], density_kg_m3: [1000, 1400], "
           "kinematic_viscosity_m2_s: {range: [1.0e-6, 9.0e-5], spacing: log}}\n"
        << "surrogate: {restarts: 2, max_iterations: 60, cv_folds: 4}\n";
  }
  const CalibrationConfig c = loadCalibrationConfig(cfgPath);
  const AnalyticBackend backend;
  CalibrationOptions o;
  o.jobs = 2;
  o.cacheDir = (dir / "cache").string();
  CalibrationStats first, second;
  const ModelData a = calibrate(c, backend, o, &first);
  EXPECT_EQ(first.runs, 16);
  EXPECT_EQ(first.executedRuns, 16);
  // "Kill" half the work: remove some cached runs; the rerun executes only those.
  int removed = 0;
  for (const auto& e : fs::directory_iterator(o.cacheDir))
    if (removed < 5 && e.path().extension() == ".json") {
      fs::remove(e.path());
      ++removed;
    }
  o.jobs = 1;  // a different pool size must not change the design or the result
  const ModelData b = calibrate(c, backend, o, &second);
  EXPECT_EQ(second.cachedRuns, 11);
  EXPECT_EQ(second.executedRuns, 5);
  ASSERT_EQ(a.trainingInputs.size(), b.trainingInputs.size());
  for (int k = 0; k < kOutputCount; ++k) EXPECT_EQ(a.outputs[k].observed, b.outputs[k].observed);
  EXPECT_EQ(a.provenance.scenarioHashes, b.provenance.scenarioHashes);
  // Same seed, same data -> the same hyperparameters, bit for bit (determinism).
  for (int k = 0; k < kOutputCount; ++k) {
    EXPECT_EQ(a.outputs[k].hyper.lengthScales, b.outputs[k].hyper.lengthScales);
    EXPECT_EQ(a.outputs[k].hyper.noiseVariance, b.outputs[k].hyper.noiseVariance);
    EXPECT_EQ(a.outputs[k].leaveOneOut.rmse, b.outputs[k].leaveOneOut.rmse);
  }
  fs::remove_all(dir);
}

// A backend that fails on the runs whose rotary speed is above a threshold.
class FailingAboveBackend final : public RunBackend {
 public:
  explicit FailingAboveBackend(double rpm) : rpm_(rpm) {}
  std::string name() const override { return "failing-above"; }
  std::string version() const override { return "1"; }
  RunResult run(const Scenario& s) const override {
    if (s.operation.rotarySpeed_rpm > rpm_) throw std::runtime_error("diverged at t = 0.1 s");
    return inner_.run(s);
  }

 private:
  double rpm_;
  AnalyticBackend inner_;
};

TEST(RomCalibrate, AFailedRunDoesNotStopTheOthers) {
  Scenario base =
      loadScenarioFile(std::string(ANNULUS_SOURCE_DIR) + "/models/scenarios/paper-benchmark.yaml");
  std::vector<Scenario> runs;
  for (double rpm : {100.0, 700.0, 200.0, 800.0, 300.0}) {
    Scenario s = base;
    s.operation.rotarySpeed_rpm = rpm;
    runs.push_back(s);
  }
  const FailingAboveBackend backend(500.0);
  for (int jobs : {1, 2}) {
    LocalExecutor exec(backend, jobs);
    std::vector<std::string> failure(runs.size(), "not called");
    exec.execute(runs, [&](std::size_t i, const RunResult& r) { failure[i] = r.failure; });
    EXPECT_EQ(failure, (std::vector<std::string>{"", "diverged at t = 0.1 s", "",
                                                 "diverged at t = 0.1 s", ""}))
        << "jobs " << jobs;
  }
}

// A calibration with failing points: the others are fitted, the failed ones are cached as failed
// (a resume does not run them again), named in the provenance, and the artifact round-trips.
TEST(RomCalibrate, FailedRunsAreCachedLeftOutOfTheFitAndNamedInTheProvenance) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "annulus_rom_calibrate_failed";
  const CalibrationConfig c =
      scratchConfig(dir, "failed-test",
                    "design: {method: sobol, initial_runs: 12, adaptive_runs: 0, seed: 3}\n"
                    "inputs: {rotary_speed_rpm: [200, 700], density_kg_m3: [1000, 1400]}\n"
                    "surrogate: {restarts: 2, max_iterations: 60, cv_folds: 4}\n");
  const FailingAboveBackend backend(600.0);
  CalibrationOptions o;
  o.jobs = 2;
  o.cacheDir = (dir / "cache").string();
  CalibrationStats first, second;
  const ModelData a = calibrate(c, backend, o, &first);
  ASSERT_GT(first.failedRuns, 0);
  ASSERT_LT(first.failedRuns, 6);
  EXPECT_EQ(first.runs, 12);
  EXPECT_EQ(a.trainingInputs.size(), static_cast<std::size_t>(12 - first.failedRuns));
  for (const auto& p : a.trainingInputs) EXPECT_LE(p.rotarySpeed_rpm, 600.0);
  ASSERT_EQ(a.provenance.failedRuns.size(), static_cast<std::size_t>(first.failedRuns));
  EXPECT_EQ(a.provenance.scenarioHashes.size(), a.trainingInputs.size());
  EXPECT_EQ(a.provenance.failedRuns[0].reason, "diverged at t = 0.1 s");
  const auto back = Model::loadText(Model(a).toJsonText(), "round trip");
  ASSERT_EQ(back->data().provenance.failedRuns.size(), a.provenance.failedRuns.size());
  EXPECT_EQ(back->data().provenance.failedRuns[0].scenarioHash,
            a.provenance.failedRuns[0].scenarioHash);
  // Resumed: nothing runs again, failed runs included.
  const ModelData b = calibrate(c, backend, o, &second);
  EXPECT_EQ(second.executedRuns, 0);
  EXPECT_EQ(second.cachedRuns, 12);
  EXPECT_EQ(second.failedRuns, first.failedRuns);
  // Too many failures is an error, not a model.
  const FailingAboveBackend mostFail(250.0);
  o.cacheDir = (dir / "cache2").string();
  try {
    (void)calibrate(c, mostFail, o, nullptr);
    ADD_FAILURE() << "expected too few runs to fit";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("too few left to fit"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(RomCalibrate, ConfigErrorsNameTheKey) {
  namespace fs = std::filesystem;
  const fs::path p = fs::temp_directory_path() / "annulus_rom_bad_config.yaml";
  {
    std::ofstream cfg(p);
    cfg << "name: bad\nscenario: " << ANNULUS_SOURCE_DIR
        << "/models/scenarios/paper-benchmark.yaml\n"
        << "desing: {}\ninputs: {rotary_speed_rpm: [900, 100], densty_kg_m3: [1000, 1200]}\n";
  }
  try {
    loadCalibrationConfig(p.string());
    FAIL();
  } catch (const InputError& e) {
    std::string all;
    for (const auto& q : e.problems()) all += q.path + ": " + q.message + "\n";
    EXPECT_NE(all.find("desing: unknown key; did you mean 'design'"), std::string::npos) << all;
    EXPECT_NE(all.find("inputs.densty_kg_m3: unknown key; did you mean 'density_kg_m3'"),
              std::string::npos)
        << all;
    EXPECT_NE(all.find("inputs.rotary_speed_rpm: lo > hi"), std::string::npos) << all;
  }
  fs::remove(p);
}

TEST(RomCli, CalibrateThenPredictJson) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "annulus_rom_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string cfg = (dir / "c.yaml").string(), model = (dir / "m.json").string();
  {
    std::ofstream f(cfg);
    f << "name: cli-test\nscenario: " << ANNULUS_SOURCE_DIR
      << "/models/scenarios/paper-benchmark.yaml\n"
      << "design: {initial_runs: 10, seed: 1}\ninputs: {rotary_speed_rpm: [200, 700], "
         "flow_rate_L_min: [30, 70]}\n"
      << "surrogate: {restarts: 1, max_iterations: 50}\n";
  }
  const std::string cli = ANNULUS_CLI;
  ASSERT_EQ(std::system((cli + " calibrate " + cfg + " --out " + model + " --jobs 2 2>" +
                         (dir / "err.txt").string() + " >/dev/null")
                            .c_str()),
            0);
  EXPECT_NE(readText((dir / "err.txt").string()).find("ETA"), std::string::npos);
  EXPECT_NE(readText((dir / "err.txt").string()).find(" rpm, "),
            std::string::npos);  // which point, what it gave
  EXPECT_NE(readText((dir / "err.txt").string()).find("friction "), std::string::npos);
  ASSERT_EQ(std::system((cli + " predict --model " + model +
                         " --set rotary_speed_rpm=450 --json >" + (dir / "p.json").string())
                            .c_str()),
            0);
  EXPECT_NE(readText((dir / "p.json").string()).find("\"friction_torque_Nm\""), std::string::npos);
  // Unknown key: exit 2 with a did-you-mean.
  const int rc = std::system((cli + " predict --model " + model + " --set rotary_sped_rpm=450 2>" +
                              (dir / "e2.txt").string() + " >/dev/null")
                                 .c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 2);
  EXPECT_NE(readText((dir / "e2.txt").string()).find("did you mean 'rotary_speed_rpm'"),
            std::string::npos);
  // --status reads the cache (m.json.cache, the default next to --out) and runs nothing.
  int removed = 0;
  for (const auto& e : fs::directory_iterator(model + ".cache"))
    if (removed < 3 && e.path().extension() == ".json") {
      fs::remove(e.path());
      ++removed;
    }
  ASSERT_EQ(std::system((cli + " calibrate " + cfg + " --out " + model + " --status --json >" +
                         (dir / "s.json").string())
                            .c_str()),
            0);
  const std::string st = readText((dir / "s.json").string());
  EXPECT_NE(st.find("\"done\": 7"), std::string::npos) << st.substr(0, 400);
  EXPECT_NE(st.find("\"to_run\": 3"), std::string::npos) << st.substr(0, 400);
  EXPECT_NE(st.find("\"rotary_speed_rpm\""), std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(model + ".cache"), fs::directory_iterator{}), 7);
  fs::remove_all(dir);
}

// The plan of a calibration from its cache: every initial point with its status, in design order,
// the same hashes as the model's provenance.
TEST(RomCalibrate, StatusFromTheCacheListsDoneFailedAndToRun) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "annulus_rom_calibrate_status";
  const CalibrationConfig c =
      scratchConfig(dir, "status-test",
                    "design: {method: maximin_lhs, initial_runs: 10, adaptive_runs: 0, seed: 5}\n"
                    "inputs: {rotary_speed_rpm: [200, 700], density_kg_m3: [1000, 1400]}\n"
                    "surrogate: {restarts: 1, max_iterations: 40, cv_folds: 4}\n");
  CalibrationOptions o;
  o.cacheDir = (dir / "cache").string();
  const CalibrationPlan empty = calibrationPlan(c, o.cacheDir);
  ASSERT_EQ(empty.initial.size(), 10u);
  EXPECT_FALSE(fs::exists(o.cacheDir)) << "a status writes nothing, not even an empty cache";
  for (const auto& r : empty.initial) EXPECT_FALSE(r.result.has_value());
  const FailingAboveBackend backend(600.0);
  const ModelData m = calibrate(c, backend, o, nullptr);
  fs::remove(fs::path(o.cacheDir) / (m.provenance.scenarioHashes[0] + ".json"));
  const CalibrationPlan plan = calibrationPlan(c, o.cacheDir);
  int done = 0, failed = 0, toRun = 0;
  for (const auto& r : plan.initial) {
    if (!r.result)
      ++toRun;
    else if (r.result->failure.empty())
      ++done;
    else {
      ++failed;
      EXPECT_GT(r.point.rotarySpeed_rpm, 600.0);
    }
  }
  EXPECT_EQ(toRun, 1);
  EXPECT_EQ(failed, static_cast<int>(m.provenance.failedRuns.size()));
  EXPECT_EQ(done, static_cast<int>(m.trainingInputs.size()) - 1);
  EXPECT_EQ(plan.otherCachedRuns, 0);
  fs::remove_all(dir);
}

// SFED and TREE are learnt as the torque that does their work (outputWorkScale): the analytic
// backend's SFED is its friction torque times omega t_avg / L exactly, so the surrogate's SFED,
// divided back, must be its friction torque (to 1 %), at a point between the training runs; the
// artifact keeps the target, round-trips it, and the report's LOO predictions give the stored CV.
TEST(RomCalibrate, EnergyOutputsAreLearntAsTheTorqueThatDoesThem) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "annulus_rom_calibrate_per_work";
  const CalibrationConfig c =
      scratchConfig(dir, "per-work-test",
                    "design: {method: maximin_lhs, initial_runs: 24, adaptive_runs: 0, seed: 11}\n"
                    "inputs: {rotary_speed_rpm: [200, 700], kinematic_viscosity_m2_s: "
                    "{range: [1.0e-6, 9.0e-5], spacing: log}}\n"
                    "surrogate: {restarts: 2, max_iterations: 80, cv_folds: 4}\n");
  CalibrationOptions o;
  o.cacheDir = (dir / "cache").string();
  const Model m(calibrate(c, AnalyticBackend(), o, nullptr));
  ASSERT_EQ(m.data().outputs.size(), static_cast<std::size_t>(kOutputCount));
  EXPECT_EQ(m.data().outputs[0].target, kTargetResidual);
  EXPECT_EQ(m.data().outputs[2].target, kTargetResidualPerWork);
  EXPECT_EQ(m.data().outputs[3].target, kTargetResidualPerWork);
  OperatingPoint p = m.data().trainingInputs[0];
  p.rotarySpeed_rpm = 517;
  p.kinematicViscosity_m2_s = 7.3e-6;
  const Prediction pr = m.predict(p);
  const Scenario s = applyOperatingPoint(m.data().baseScenario, p);
  const FeatureParameters fp = featureParametersFromScenario(s, derive(s));
  const double w = outputWorkScale(fp)[2];
  EXPECT_NEAR(w, 517 * 2 * kPi / 60 * averagingWindow_s(fp) / s.string.length_m, 1e-12 * w);
  EXPECT_NEAR(pr.sfed_J_per_m.mean / w, pr.frictionTorque_Nm.mean,
              0.01 * pr.frictionTorque_Nm.mean);
  const RunResult truth = AnalyticBackend().run(s);
  EXPECT_NEAR(pr.sfed_J_per_m.mean, truth.sfed_J_per_m, 0.03 * truth.sfed_J_per_m);
  const auto again = Model::loadText(m.toJsonText());
  const Prediction pr2 = again->predict(p);
  EXPECT_EQ(again->data().outputs[2].target, kTargetResidualPerWork);
  EXPECT_EQ(pr2.sfed_J_per_m.mean, pr.sfed_J_per_m.mean);
  EXPECT_EQ(pr2.tree_J.std, pr.tree_J.std);
  for (int k : {2, 3}) {
    const auto loo = leaveOneOutPredictions(m, k);
    double ssRes = 0, mean = 0;
    for (const auto& l : loo) mean += l.computed / static_cast<double>(loo.size());
    double ssTot = 0;
    for (const auto& l : loo) {
      ssRes += (l.computed - l.predicted) * (l.computed - l.predicted);
      ssTot += (l.computed - mean) * (l.computed - mean);
    }
    EXPECT_NEAR(1.0 - ssRes / ssTot, m.data().outputs[static_cast<std::size_t>(k)].leaveOneOut.q2,
                1e-9);
  }
  fs::remove_all(dir);
}

// Each adaptive round's choice is recorded in the cache with the runs it was fitted to; a resumed
// calibration takes the recorded points instead of choosing again (so a change in the surrogate's
// code never turns runs already made into new ones), and ignores a record fitted to other runs.
TEST(RomCalibrate, AResumedCalibrationTakesTheAdaptivePointsChosenBefore) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "annulus_rom_calibrate_adaptive_record";
  const CalibrationConfig c = scratchConfig(
      dir, "adaptive-record-test",
      "design: {method: sobol, initial_runs: 10, adaptive_runs: 4, adaptive_batch: 2, "
      "seed: 3, candidates: 64}\n"
      "inputs: {rotary_speed_rpm: [200, 700], density_kg_m3: [1000, 1400]}\n"
      "surrogate: {restarts: 1, max_iterations: 40, cv_folds: 4}\n");
  CalibrationOptions o;
  o.cacheDir = (dir / "cache").string();
  const AnalyticBackend backend;
  const ModelData a = calibrate(c, backend, o, nullptr);
  ASSERT_EQ(a.trainingInputs.size(), 14u);
  const fs::path round1 = fs::path(o.cacheDir) / "adaptive-rounds" / "round-1.json";
  ASSERT_TRUE(fs::exists(round1));
  ASSERT_TRUE(fs::exists(fs::path(o.cacheDir) / "adaptive-rounds" / "round-2.json"));
  nlohmann::json rec = nlohmann::json::parse(std::ifstream(round1));
  ASSERT_EQ(rec["fitted_to"].size(), 10u);
  ASSERT_EQ(rec["chosen"].size(), 2u);
  EXPECT_EQ(rec["chosen"][0]["rotary_speed_rpm"].get<double>(),
            a.trainingInputs[10].rotarySpeed_rpm);
  // --status lists the recorded points with their runs; a round with a run missing ends the list.
  CalibrationPlan plan = calibrationPlan(c, o.cacheDir);
  ASSERT_EQ(plan.adaptive.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(plan.adaptive[i].scenarioHash, a.provenance.scenarioHashes[10 + i]);
    EXPECT_TRUE(plan.adaptive[i].result.has_value());
  }
  EXPECT_EQ(plan.otherCachedRuns, 0);
  fs::remove(fs::path(o.cacheDir) / (a.provenance.scenarioHashes[11] + ".json"));
  plan = calibrationPlan(c, o.cacheDir);
  ASSERT_EQ(plan.adaptive.size(), 2u);
  EXPECT_FALSE(plan.adaptive[1].result.has_value());
  EXPECT_EQ(plan.otherCachedRuns, 2) << "round 2's runs, not listed while round 1 is incomplete";
  // An edited choice is what the rerun takes (the code would not choose 333 rpm, 1111 kg/m3).
  rec["chosen"][0]["rotary_speed_rpm"] = 333.0;
  rec["chosen"][0]["density_kg_m3"] = 1111.0;
  std::ofstream(round1) << rec.dump();
  CalibrationStats st;
  const ModelData b = calibrate(c, backend, o, &st);
  ASSERT_EQ(b.trainingInputs.size(), 14u);
  EXPECT_EQ(b.trainingInputs[10].rotarySpeed_rpm, 333.0);
  EXPECT_EQ(b.trainingInputs[10].density_kg_m3, 1111.0);
  EXPECT_EQ(b.trainingInputs[11].rotarySpeed_rpm, a.trainingInputs[11].rotarySpeed_rpm);
  EXPECT_GE(st.executedRuns, 1);  // the edited point is new
  // A record fitted to other runs is not taken: the round is chosen again (and re-recorded).
  rec["fitted_to"][0] = "0000000000000000";
  std::ofstream(round1) << rec.dump();
  const ModelData d = calibrate(c, backend, o, nullptr);
  EXPECT_EQ(d.trainingInputs[10].rotarySpeed_rpm, a.trainingInputs[10].rotarySpeed_rpm);
  EXPECT_EQ(
      nlohmann::json::parse(std::ifstream(round1))["chosen"][0]["rotary_speed_rpm"].get<double>(),
      a.trainingInputs[10].rotarySpeed_rpm);
  fs::remove_all(dir);
}

}  // namespace
