// Model artifact (round trip, checksum, rejection of corrupted files) and the Advisor facade
// (input validation naming each field, envelope flag and widened uncertainty).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "annulus/advisory/advisor.hpp"
#include "annulus/core/error.hpp"
#include "annulus/rom/backend.hpp"
#include "annulus/rom/model.hpp"
#include "annulus/rom/operating_point.hpp"
#include "annulus/rom/sha256.hpp"

namespace {

using namespace annulus;

const std::string kFixture =
    std::string(ANNULUS_SOURCE_DIR) + "/tests/fixtures/analytic-model.json";

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Re-seals an edited artifact so that only the edit (not the checksum) is what the loader sees.
std::string reseal(nlohmann::json j) {
  j.erase("checksum");
  const std::string body = j.dump();
  j["checksum"] = {{"algorithm", "sha256"}, {"value", rom::sha256Hex(body)}};
  return j.dump(2);
}

bool mentions(const InputError& e, const std::string& pathPart) {
  for (const auto& p : e.problems())
    if (p.path.find(pathPart) != std::string::npos) return true;
  return false;
}

OperatingPoint centrePoint() {
  OperatingPoint p;
  p.rotarySpeed_rpm = 450;
  p.feedForce_N = 7500;
  p.flowRate_L_min = 50;
  p.kinematicViscosity_m2_s = 1e-5;
  p.density_kg_m3 = 1200;
  p.frictionCoefficient = 0.3;
  p.formationModulus_Pa = 52e9;
  p.pumpPressure_Pa = 4e6;
  return p;
}

TEST(RomSha256, MatchesFips180TestVectors) {
  EXPECT_EQ(rom::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(rom::sha256Hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(rom::sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(rom::sha256Hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(RomModel, FixtureLoadsAndIsLabelledAsTestFixture) {
  const auto m = rom::Model::loadFile(kFixture);
  EXPECT_EQ(m->data().name, "test-fixture-analytic");
  EXPECT_NE(m->data().provenance.solver.find("test fixture"), std::string::npos);
  EXPECT_EQ(m->data().schemaVersion, rom::kSchemaVersion);
  EXPECT_GE(m->data().trainingInputs.size(), 40u);
  EXPECT_EQ(m->data().provenance.scenarioHashes.size(), m->data().trainingInputs.size());
}

TEST(RomModel, RoundTripGivesIdenticalPredictions) {
  const auto a = rom::Model::loadFile(kFixture);
  const auto b = rom::Model::loadText(a->toJsonText(), "round-trip");
  EXPECT_EQ(a->toJsonText(), b->toJsonText());
  const Prediction pa = a->predict(centrePoint()), pb = b->predict(centrePoint());
  EXPECT_EQ(pa.frictionTorque_Nm.mean, pb.frictionTorque_Nm.mean);
  EXPECT_EQ(pa.frictionTorque_Nm.std, pb.frictionTorque_Nm.std);
  EXPECT_EQ(pa.tree_J.mean, pb.tree_J.mean);
  EXPECT_EQ(pa.risk.score, pb.risk.score);
}

TEST(RomModel, RejectsAlteredContentByChecksum) {
  nlohmann::json j = nlohmann::json::parse(readText(kFixture));
  j["outputs"][0]["target_mean"] = j["outputs"][0]["target_mean"].get<double>() + 1e-9;
  try {
    rom::Model::loadText(j.dump(2), "altered.json");
    FAIL() << "an altered artifact was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(mentions(e, "checksum.value"));
  }
}

TEST(RomModel, RejectsTruncatedAndNonJsonFiles) {
  const std::string text = readText(kFixture);
  EXPECT_THROW(rom::Model::loadText(text.substr(0, text.size() / 2), "truncated.json"), InputError);
  EXPECT_THROW(rom::Model::loadText("[1, 2, 3]", "array.json"), InputError);
  EXPECT_THROW(rom::Model::loadFile("/nonexistent/model.json"), InputError);
}

TEST(RomModel, NamesEachBadFieldEvenWhenResealed) {
  nlohmann::json j = nlohmann::json::parse(readText(kFixture));
  j["schema_version"] = "annulus-rom/99";
  j["outputs"][2]["hyperparameters"]["length_scales"][3] = -1.0;
  j["outputs"][1].erase("target_scale");
  j["envelope"][0]["input"] = "rpm";
  try {
    rom::Model::loadText(reseal(j), "edited.json");
    FAIL() << "a bad artifact was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(mentions(e, "schema_version"));
    EXPECT_TRUE(mentions(e, "outputs[2].hyperparameters.length_scales[3]"));
    EXPECT_TRUE(mentions(e, "outputs[1].target_scale"));
    EXPECT_TRUE(mentions(e, "envelope[0].input"));
    EXPECT_FALSE(mentions(e, "checksum"));
  }
}

TEST(RomModel, RejectsNonFiniteNumbers) {
  // JSON has no NaN literal; a non-number where a number belongs is the way it arrives.
  nlohmann::json j = nlohmann::json::parse(readText(kFixture));
  j["outputs"][0]["hyperparameters"]["signal_variance"] = "NaN";
  j["features"]["mean"][0] = nullptr;
  try {
    rom::Model::loadText(reseal(j), "nan.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(mentions(e, "outputs[0].hyperparameters.signal_variance"));
    EXPECT_TRUE(mentions(e, "features.mean[0]"));
  }
}

TEST(RomAdvisor, InfoDescribesTheModel) {
  const auto adv = Advisor::fromFile(kFixture);
  const ModelInfo i = adv->info();
  EXPECT_EQ(i.name, "test-fixture-analytic");
  EXPECT_EQ(i.path, kFixture);
  EXPECT_EQ(i.envelope.size(), 8u);
  EXPECT_EQ(i.envelope[0].first, "rotary_speed_rpm");
  EXPECT_DOUBLE_EQ(i.envelope[0].second.first, 100.0);
  EXPECT_DOUBLE_EQ(i.envelope[0].second.second, 800.0);
  EXPECT_GT(i.trainingRuns, 0);
}

TEST(RomAdvisor, RejectsBadInputNamingEachField) {
  const auto adv = Advisor::fromFile(kFixture);
  OperatingPoint p = centrePoint();
  p.rotarySpeed_rpm = std::numeric_limits<double>::quiet_NaN();
  p.density_kg_m3 = -5;
  p.kinematicViscosity_m2_s = 0.0;
  p.frictionCoefficient = std::numeric_limits<double>::infinity();
  try {
    adv->predict(p);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.problems().size(), 4u);
    EXPECT_TRUE(mentions(e, "rotary_speed_rpm"));
    EXPECT_TRUE(mentions(e, "density_kg_m3"));
    EXPECT_TRUE(mentions(e, "kinematic_viscosity_m2_s"));
    EXPECT_TRUE(mentions(e, "friction_coefficient"));
  }
}

TEST(RomAdvisor, InsideEnvelopeIsFiniteAndAccurateAgainstTheTrainingBackend) {
  const auto adv = Advisor::fromFile(kFixture);
  const Prediction p = adv->predict(centrePoint());
  EXPECT_TRUE(p.inEnvelope);
  EXPECT_TRUE(p.outOfEnvelope.empty());
  EXPECT_FALSE(p.recomputationSuggested);
  EXPECT_DOUBLE_EQ(p.uncertaintyWidening, 1.0);
  for (const Estimate* e : {&p.frictionTorque_Nm, &p.deviationAngle_deg, &p.sfed_J_per_m, &p.tree_J,
                            &p.contactForce_N}) {
    EXPECT_TRUE(std::isfinite(e->mean));
    EXPECT_GT(e->std, 0.0);
  }
  EXPECT_EQ(p.modes.size(), 10u);
  EXPECT_EQ(p.modelName, "test-fixture-analytic");
  // The fixture was trained on the analytic backend: at an interior point the surrogate must
  // reproduce it within 3% (friction torque, contact force) and 1 deg (deviation).
  const rom::RunResult truth = rom::AnalyticBackend().run(
      rom::applyOperatingPoint(adv->model().data().baseScenario, centrePoint()));
  EXPECT_NEAR(p.frictionTorque_Nm.mean, truth.frictionTorque_Nm, 0.03 * truth.frictionTorque_Nm);
  EXPECT_NEAR(p.contactForce_N.mean, truth.contactForce_N, 0.03 * truth.contactForce_N);
  EXPECT_NEAR(p.deviationAngle_deg.mean, truth.deviationAngle_deg, 1.0);
}

TEST(RomAdvisor, OutsideEnvelopeIsFlaggedAndUncertaintyWidened) {
  const auto adv = Advisor::fromFile(kFixture);
  OperatingPoint in = centrePoint();
  in.rotarySpeed_rpm = 800;  // on the boundary: inside
  OperatingPoint out = in;
  out.rotarySpeed_rpm = 1000;  // 200 rpm past a 700 rpm wide range
  const Prediction pi = adv->predict(in), po = adv->predict(out);
  EXPECT_TRUE(pi.inEnvelope);
  EXPECT_FALSE(po.inEnvelope);
  EXPECT_TRUE(po.recomputationSuggested);
  ASSERT_EQ(po.outOfEnvelope.size(), 1u);
  EXPECT_NE(po.outOfEnvelope[0].find("rotary_speed_rpm"), std::string::npos);
  const double expectedWidening = 1.0 + adv->model().data().wideningPerRange * 200.0 / 700.0;
  EXPECT_NEAR(po.uncertaintyWidening, expectedWidening, 1e-12);
  EXPECT_GT(po.frictionTorque_Nm.std, pi.frictionTorque_Nm.std);
  // A fixed input (formation modulus calibrated at 52 GPa only) is outside at any other value.
  OperatingPoint f = centrePoint();
  f.formationModulus_Pa = 30e9;
  const Prediction pf = adv->predict(f);
  EXPECT_FALSE(pf.inEnvelope);
  EXPECT_NE(pf.outOfEnvelope[0].find("formation_modulus_Pa"), std::string::npos);
}

TEST(RomAdvisor, RiskIsHighOnAModeAndLowInsideASafeWindow) {
  const auto adv = Advisor::fromFile(kFixture);
  OperatingPoint p = centrePoint();
  const Prediction ref = adv->predict(p);
  ASSERT_GE(ref.modes.size(), 6u);
  // Natural frequencies do not depend on rpm in this model: put 1x on a mode.
  const double fMode = ref.modes[5].frequency_Hz;
  p.rotarySpeed_rpm = 60.0 * fMode;
  ASSERT_GT(p.rotarySpeed_rpm, 100.0);
  ASSERT_LT(p.rotarySpeed_rpm, 800.0);
  const Prediction on = adv->predict(p);
  EXPECT_EQ(on.risk.level, RiskLevel::High);
  EXPECT_GT(on.risk.score, 0.99);
  EXPECT_NEAR(on.risk.nearestModeFrequency_Hz, fMode, 1e-9 * fMode);
  // The middle of the widest safe window is at least 15% from every excitation: LOW.
  RpmWindow widest = ref.risk.safeRpmWindows.front();
  for (const RpmWindow& w : ref.risk.safeRpmWindows)
    if (w.to_rpm - w.from_rpm > widest.to_rpm - widest.from_rpm) widest = w;
  p.rotarySpeed_rpm = 0.5 * (widest.from_rpm + widest.to_rpm);
  const Prediction safe = adv->predict(p);
  EXPECT_EQ(safe.risk.level, RiskLevel::Low);
  EXPECT_GE(safe.risk.margin, 0.15);
}

TEST(RomAdvisor, ConcurrentPredictionsEqualSerialOnes) {
  const auto adv = Advisor::fromFile(kFixture);
  std::vector<OperatingPoint> pts;
  for (int i = 0; i < 64; ++i) {
    OperatingPoint p = centrePoint();
    p.rotarySpeed_rpm = 100 + 10.0 * i;
    p.density_kg_m3 = 1000 + 6.0 * i;
    pts.push_back(p);
  }
  std::vector<double> serial;
  for (const auto& p : pts)
    serial.push_back(adv->predict(p).frictionTorque_Nm.std + adv->predict(p).modes[0].frequency_Hz);
  std::vector<std::vector<double>> par(4, std::vector<double>(pts.size()));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < pts.size(); ++i)
        par[t][i] =
            adv->predict(pts[i]).frictionTorque_Nm.std + adv->predict(pts[i]).modes[0].frequency_Hz;
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(par[t], serial);
}

TEST(RomOperatingPoint, UnknownKeySuggestsTheClosest) {
  OperatingPoint p;
  try {
    rom::setOperatingPointField(p, "rotary_sped_rpm", 100);
    FAIL();
  } catch (const InputError& e) {
    ASSERT_EQ(e.problems().size(), 1u);
    EXPECT_NE(e.problems()[0].message.find("rotary_speed_rpm"), std::string::npos);
  }
  rom::setOperatingPointField(p, "flow_rate_L_min", 42);
  EXPECT_EQ(p.flowRate_L_min, 42);
}

// The shipped model's surrogate is fitted across the floating regime, where friction torque, SFED
// and contact force approach 0 and a GP mean can dip below it: over a grid of the calibrated
// envelope that reaches the floating corner (fast, viscous, low friction), the served means of
// the non-negative outputs are never below 0 and every figure is finite.
TEST(RomAdvisor, NonNegativeOutputsAreNeverServedBelowZeroOnTheShippedModel) {
  const auto adv =
      Advisor::fromFile(std::string(ANNULUS_SOURCE_DIR) + "/models/slimhole-76mm/model.json");
  const auto& env = adv->model().data().envelope;
  OperatingPoint p = centrePoint();
  int n = 0;
  for (double rpmFrac : {0.0, 0.5, 0.85, 1.0})
    for (double nuFrac : {0.0, 0.6, 1.0})
      for (double muFrac : {0.0, 0.5, 1.0})
        for (double feedFrac : {0.0, 1.0}) {
          auto at = [&](const char* key, double f) {
            for (const auto& e : env)
              if (e.input == key) return e.lo + f * (e.hi - e.lo);
            ADD_FAILURE() << "no envelope for " << key;
            return 0.0;
          };
          p.rotarySpeed_rpm = at("rotary_speed_rpm", rpmFrac);
          p.kinematicViscosity_m2_s = at("kinematic_viscosity_m2_s", nuFrac);
          p.frictionCoefficient = at("friction_coefficient", muFrac);
          p.feedForce_N = at("feed_force_N", feedFrac);
          const Prediction r = adv->predict(p);
          for (const Estimate* e :
               {&r.frictionTorque_Nm, &r.sfed_J_per_m, &r.tree_J, &r.contactForce_N}) {
            EXPECT_GE(e->mean, 0.0)
                << p.rotarySpeed_rpm << " rpm, " << p.kinematicViscosity_m2_s << " m2/s";
            EXPECT_TRUE(std::isfinite(e->std));
          }
          EXPECT_TRUE(std::isfinite(r.deviationAngle_deg.mean));
          ++n;
        }
  EXPECT_EQ(n, 72);
}

// The shipped model is two-level and serves its fine level (the calibration preset at 0.3 mm):
// - the accuracy it records meets the two-level targets (docs/multi-fidelity.md): deviation LOO
//   RMSE over the fine runs at most half of the coarse level's on the same runs, friction-torque
//   LOO Q2 at least 0.95;
// - the coarse level's error on the fine runs, recomputed here from the artifact's fine runs, is
//   the recorded one;
// - at the study's benchmark point (600 rpm, 10 kN, water; not a fine run), the served deviation
//   is nearer a computed fine-preset run than the coarse level's and within its 95 % interval:
//   `annulus simulate models/scenarios/paper-benchmark.yaml --fidelity calibration_fine` (commit
//   32187d5, one thread) gave 13.437 deg, friction torque 14.94 N m and contact force 1162 N.
TEST(ShippedModel, ServesTheFineLevelWithinTheTwoLevelTargets) {
  const auto adv =
      Advisor::fromFile(std::string(ANNULUS_SOURCE_DIR) + "/models/slimhole-76mm/model.json");
  const rom::Model& m = adv->model();
  ASSERT_TRUE(m.multiFidelity());
  const rom::FineLevel& fine = *m.data().fine;
  ASSERT_GE(fine.inputs.size(), 12u);
  constexpr int kFriction = 0, kDeviation = 1;
  ASSERT_EQ(std::string(rom::outputNames()[kFriction]), "friction_torque_Nm");
  ASSERT_EQ(std::string(rom::outputNames()[kDeviation]), "deviation_angle_deg");
  const rom::FineOutputModel& dev = fine.outputs[kDeviation];
  EXPECT_LE(dev.leaveOneOut.rmse, 0.5 * dev.coarseOnFine.rmse);
  EXPECT_GE(fine.outputs[kFriction].leaveOneOut.q2, 0.95);

  double sq = 0;
  for (std::size_t i = 0; i < fine.inputs.size(); ++i) {
    const double e = m.predictCoarse(fine.inputs[i]).deviationAngle_deg.mean - dev.observed[i];
    sq += e * e;
  }
  EXPECT_NEAR(std::sqrt(sq / static_cast<double>(fine.inputs.size())), dev.coarseOnFine.rmse,
              1e-6 * dev.coarseOnFine.rmse);

  OperatingPoint p = rom::operatingPointOf(m.data().baseScenario);
  p.rotarySpeed_rpm = 600;
  p.feedForce_N = 10000;
  const double computedFine_deg = 13.437;
  const Prediction served = adv->predict(p), coarse = m.predictCoarse(p);
  EXPECT_EQ(served.modelVersion, "3.1.0");
  EXPECT_LT(std::abs(served.deviationAngle_deg.mean - computedFine_deg),
            std::abs(coarse.deviationAngle_deg.mean - computedFine_deg));
  EXPECT_LT(std::abs(served.deviationAngle_deg.mean - computedFine_deg),
            1.96 * served.deviationAngle_deg.std);
  std::printf(
      "[measured] benchmark point: served deviation %.2f +- %.2f deg, coarse level %.2f, "
      "computed at the fine preset %.2f\n",
      served.deviationAngle_deg.mean, served.deviationAngle_deg.std, coarse.deviationAngle_deg.mean,
      computedFine_deg);
}

}  // namespace
