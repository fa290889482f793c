// The setpoint optimiser and the friction inversion, on an analytic stand-in for the ROM (so the
// right answers are known): feasible, no worse than the current point, deterministic, within
// budget.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <random>

#include "annulus/advisory/advisor.hpp"
#include "annulus/advisory/friction.hpp"
#include "annulus/advisory/recommend.hpp"
#include "annulus/core/error.hpp"

using namespace annulus;
using namespace annulus::advisory;

namespace {

// Soft-string torque scaled by simple fluid effects; lateral mode frequencies fixed; resonance
// risk by the 15% rule against 1x rpm. Not physics: a known function to test the search against.
Prediction analyticPredict(const OperatingPoint& p) {
  Prediction out;
  const double base = p.frictionCoefficient * 80.0 * 20.0 * 0.0355;  // mu w L R2
  const double flowFactor = 1.0 - 0.3 * (p.flowRate_L_min - 30.0) / 40.0;
  const double lognu = std::log10(p.kinematicViscosity_m2_s);  // -6 .. -4
  const double viscFactor = 1.0 - 0.25 * (lognu + 6.0);
  const double densFactor = 1.0 - 0.4 * (p.density_kg_m3 - 1000.0) / 1000.0;
  const double t = base * flowFactor * viscFactor * densFactor;
  out.frictionTorque_Nm = {t, 0.03 * t + 0.05};
  out.tree_J = {20.0 * t + 100.0 * (lognu + 6.0) * (lognu + 6.0), 2.0};
  out.deviationAngle_deg = {10.0 - 30.0 * (lognu + 6.0), 1.0};
  out.contactForce_N = {100.0, 5.0};
  out.sfed_J_per_m = {t, 0.1};
  out.modes = {{3.0, "lateral"}, {8.0, "lateral"}};
  const double f1x = p.rotarySpeed_rpm / 60.0;
  double bestMargin = 1e9;
  for (int k = 0; k < 2; ++k) {
    const double m = std::abs(f1x - out.modes[k].frequency_Hz) / out.modes[k].frequency_Hz;
    if (m < bestMargin) {
      bestMargin = m;
      out.risk.nearestMode = k + 1;
      out.risk.nearestModeFrequency_Hz = out.modes[k].frequency_Hz;
    }
  }
  out.risk.margin = bestMargin;
  out.risk.nearestExcitation = "1x";
  out.risk.score = std::max(0.0, 1.0 - bestMargin / 0.15);
  out.risk.level = bestMargin < 0.05   ? RiskLevel::High
                   : bestMargin < 0.15 ? RiskLevel::Moderate
                                       : RiskLevel::Low;
  out.inEnvelope = p.flowRate_L_min >= 30 && p.flowRate_L_min <= 70 && p.rotarySpeed_rpm <= 800;
  return out;
}

RecommendRequest baseRequest() {
  RecommendRequest r;
  r.current.rotarySpeed_rpm = 180;  // 3 Hz: on mode 1, HIGH risk
  r.current.flowRate_L_min = 40;
  r.current.kinematicViscosity_m2_s = 1e-6;
  r.current.density_kg_m3 = 1000;
  r.current.frictionCoefficient = 0.36;
  r.current.pumpPressure_Pa = 2e6;
  r.limits.rotarySpeed_rpm = {60, 700};
  r.limits.flowRate_L_min = {30, 70};
  r.limits.kinematicViscosity_m2_s = {1e-6, 9e-5};
  r.limits.density_kg_m3 = {1000, 1400};
  r.geometry.annularArea_m2 = 3.14159 * (0.038 * 0.038 - 0.0355 * 0.0355);
  r.budget = std::chrono::microseconds(5000);
  r.maxEvaluations = 400;
  return r;
}

}  // namespace

TEST(Recommend, AnswerIsFeasibleAndNoWorseThanCurrent) {
  const RecommendRequest req = baseRequest();
  const Recommendation r = recommend(req, analyticPredict);
  ASSERT_TRUE(r.feasibleFound);
  EXPECT_FALSE(r.currentFeasible);  // HIGH risk at 180 rpm
  const Prediction atBest = analyticPredict(r.best);
  EXPECT_EQ(atBest.risk.level, RiskLevel::Low);
  EXPECT_LE(atBest.frictionTorque_Nm.mean, analyticPredict(req.current).frictionTorque_Nm.mean);
  EXPECT_GT(r.improvement.mean, 0.0);
  EXPECT_GT(r.improvement.std, 0.0);
  // The analytic optimum: max flow, max viscosity, max density (rpm only matters for risk).
  EXPECT_NEAR(r.best.flowRate_L_min, 70.0, 1.0);
  EXPECT_NEAR(std::log10(r.best.kinematicViscosity_m2_s), std::log10(9e-5), 0.05);
  EXPECT_NEAR(r.best.density_kg_m3, 1400.0, 10.0);
  EXPECT_GE(r.best.rotarySpeed_rpm, 60.0);
  EXPECT_LE(r.best.rotarySpeed_rpm, 700.0);
  EXPECT_FALSE(r.reasons.empty());
}

TEST(Recommend, SingleChangesAreRankedAndAtMostThree) {
  const Recommendation r = recommend(baseRequest(), analyticPredict);
  ASSERT_FALSE(r.singleChanges.empty());
  EXPECT_LE(r.singleChanges.size(), 3u);
  for (std::size_t i = 1; i < r.singleChanges.size(); ++i)
    EXPECT_GE(r.singleChanges[i - 1].improvement.mean, r.singleChanges[i].improvement.mean);
  for (const auto& c : r.singleChanges) EXPECT_GT(c.improvement.mean, 0.0);
}

TEST(Recommend, ConstraintsAreHonoured) {
  RecommendRequest req = baseRequest();
  req.limits.maxAbsDeviationAngle_deg = 20.0;  // viscosity above ~2.2e-6 deviates too far left
  req.limits.minAnnularVelocity_m_s = 1.3;     // needs flow >= ~45 L/min
  req.limits.maxPumpPressure_Pa = 4e6;
  const Recommendation r = recommend(req, analyticPredict);
  ASSERT_TRUE(r.feasibleFound);
  const Prediction p = analyticPredict(r.best);
  EXPECT_LE(std::abs(p.deviationAngle_deg.mean), 20.0);
  EXPECT_GE(r.best.flowRate_L_min / 60000.0 / req.geometry.annularArea_m2, 1.3);
  EXPECT_LE(scaledPumpPressure_Pa(req.current, r.best), 4e6);
}

TEST(Recommend, Deterministic) {
  const Recommendation a = recommend(baseRequest(), analyticPredict);
  const Recommendation b = recommend(baseRequest(), analyticPredict);
  EXPECT_EQ(a.best.rotarySpeed_rpm, b.best.rotarySpeed_rpm);
  EXPECT_EQ(a.best.flowRate_L_min, b.best.flowRate_L_min);
  EXPECT_EQ(a.best.kinematicViscosity_m2_s, b.best.kinematicViscosity_m2_s);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(Recommend, HoldsItsTimeBudgetWithASlowModel) {
  RecommendRequest req = baseRequest();
  req.maxEvaluations = 1'000'000;  // only the clock can stop it
  req.budget = std::chrono::microseconds(5000);
  // Each prediction costs ~50 us: the full search would need far more than 5 ms. What is checked
  // is the behaviour, not the machine's speed: once the budget is spent, the search starts no new
  // evaluation except the single-change ranking (at most 4) and the one already in flight.
  // The budget runs from the search's start, just before its first evaluation (the current
  // point), not from before recommend() validates the request: that time (longer under the
  // sanitizers) would count evaluations made within the budget as made after it.
  std::optional<std::chrono::steady_clock::time_point> start;
  int afterBudget = 0;
  auto slow = [&](const OperatingPoint& p) {
    const auto t0 = std::chrono::steady_clock::now();
    if (!start) start = t0;
    if (t0 - *start > req.budget) ++afterBudget;
    while (std::chrono::steady_clock::now() - t0 < std::chrono::microseconds(50)) {
    }
    return analyticPredict(p);
  };
  const Recommendation r = recommend(req, slow);
  EXPECT_LE(afterBudget, 8)
      << "evaluations started after the budget was spent (4 ranking + clock skew)";
  EXPECT_LT(r.evaluations, 140);
  EXPECT_LT(r.elapsed_s, 0.05) << "an order of magnitude over the budget: it did not stop";
}

TEST(Recommend, OutsideEnvelopeRecommendsOnlyInsideAndSuggestsRecomputation) {
  RecommendRequest req = baseRequest();
  req.current.flowRate_L_min = 80;  // outside the analytic envelope (30-70)
  req.limits.flowRate_L_min = {20, 90};
  const Recommendation r = recommend(req, analyticPredict);
  EXPECT_TRUE(r.outsideEnvelope);
  EXPECT_TRUE(r.recomputationSuggested);
  ASSERT_TRUE(r.feasibleFound);
  EXPECT_TRUE(analyticPredict(r.best).inEnvelope);
}

TEST(Recommend, InfeasibleLimitsSaySoWithReasons) {
  RecommendRequest req = baseRequest();
  req.limits.rotarySpeed_rpm = {175, 185};  // every rpm is on mode 1
  const Recommendation r = recommend(req, analyticPredict);
  EXPECT_FALSE(r.feasibleFound);
  bool found = false;
  for (const auto& s : r.reasons) found |= s.find("resonance risk") != std::string::npos;
  EXPECT_TRUE(found);
}

TEST(Recommend, BadRequestNamesTheField) {
  RecommendRequest req = baseRequest();
  req.current.flowRate_L_min = std::nan("");
  req.limits.density_kg_m3 = {1400, 1000};
  try {
    recommend(req, analyticPredict);
    FAIL();
  } catch (const InputError& e) {
    std::vector<std::string> paths;
    for (const auto& p : e.problems()) paths.push_back(p.path);
    EXPECT_NE(std::find(paths.begin(), paths.end(), "current.flow_rate_L_min"), paths.end());
    EXPECT_NE(std::find(paths.begin(), paths.end(), "limits.density_kg_m3"), paths.end());
  }
}

TEST(EstimateFriction, RecoversKnownCoefficientWithin5PercentUnderNoise) {
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 0.2);  // N m
  FrictionMeasurement m;
  m.point = baseRequest().current;
  m.point.rotarySpeed_rpm = 400;
  m.point.feedForce_N = 8000;
  m.sealTorque_Nm = 0.46;
  m.bitFrictionCoefficient = 0.3529;
  m.bitRadius_m = 0.038;
  m.torqueNoise_Nm = 0.2;
  for (double muTrue : {0.1, 0.25, 0.36, 0.45}) {
    OperatingPoint p = m.point;
    p.frictionCoefficient = muTrue;
    const double bit = 2.0 / 3.0 * 0.3529 * 8000 * 0.038;
    m.surfaceTorque_Nm = analyticPredict(p).frictionTorque_Nm.mean + 0.46 + bit + noise(rng);
    const FrictionEstimate e = estimateFriction(m, analyticPredict, 0.05, 0.6);
    EXPECT_NEAR(e.frictionCoefficient, muTrue, 0.05 * muTrue) << muTrue;
    EXPECT_LE(e.lower95, e.frictionCoefficient);
    EXPECT_GE(e.upper95, e.frictionCoefficient);
    EXPECT_LE(e.lower95, muTrue);
    EXPECT_GE(e.upper95, muTrue);
    EXPECT_FALSE(e.atBound);
  }
}

TEST(EstimateFriction, TorqueBeyondTheModelIsFlaggedAtBound) {
  FrictionMeasurement m;
  m.point = baseRequest().current;
  m.surfaceTorque_Nm = 500.0;
  const FrictionEstimate e = estimateFriction(m, analyticPredict, 0.05, 0.6);
  EXPECT_TRUE(e.atBound);
  EXPECT_DOUBLE_EQ(e.frictionCoefficient, 0.6);
  EXPECT_FALSE(e.note.empty());
  m.surfaceTorque_Nm = -1.0;
  EXPECT_THROW(estimateFriction(m, analyticPredict, 0.05, 0.6), InputError);
}

TEST(FrictionTrend, AlertsWhenTheSmoothedCoefficientDrifts) {
  FrictionTrend trend;
  FrictionTrend::State s;
  for (int i = 0; i < 10; ++i) s = trend.add(0.30);
  ASSERT_TRUE(s.baseline.has_value());
  EXPECT_NEAR(*s.baseline, 0.30, 1e-12);
  EXPECT_FALSE(s.alert);
  int framesToAlert = 0;
  for (int i = 0; i < 50 && !s.alert; ++i, ++framesToAlert) s = trend.add(0.40);  // cuttings bed
  EXPECT_TRUE(s.alert);
  EXPECT_GT(framesToAlert, 1);  // smoothed: one frame of noise does not raise it
  EXPECT_NE(s.message.find("rising"), std::string::npos);
}

// The embedding facade on the shipped model: recommend and estimate friction in-process.

TEST(AdvisorFacade, RecommendAndEstimateFrictionOnTheShippedModel) {
  const auto advisor = Advisor::fromFile(ANNULUS_SOURCE_DIR "/models/slimhole-76mm/model.json");
  const RuleSet rules =
      RuleSet::fromFile(ANNULUS_SOURCE_DIR "/models/advisory/field-strategies.yaml");
  RecommendRequest req;
  req.current.rotarySpeed_rpm = 600;
  req.current.feedForce_N = 10000;
  req.current.flowRate_L_min = 50;
  req.current.kinematicViscosity_m2_s = 1e-6;
  req.current.density_kg_m3 = 1000;
  req.current.frictionCoefficient = 0.3621;
  req.current.formationModulus_Pa = 52e9;
  req.current.pumpPressure_Pa = 0.5e6;
  req.limits.rotarySpeed_rpm = {100, 800};
  const Recommendation r = advisor->recommend(req, &rules);
  EXPECT_FALSE(r.rules.empty());
  EXPECT_FALSE(r.reasons.empty());
  if (r.feasibleFound) {
    EXPECT_EQ(advisor->predict(r.best).risk.level, RiskLevel::Low);
    if (r.currentFeasible) {
      EXPECT_GE(r.improvement.mean, 0.0);  // no worse than the current point
    }
  }
  // Friction inversion on the model's own torque recovers the coefficient (within 5%).
  OperatingPoint p = req.current;
  p.frictionCoefficient = 0.3;
  FrictionMeasurement m;
  m.point = p;
  m.surfaceTorque_Nm = advisor->predict(p).frictionTorque_Nm.mean;
  const FrictionEstimate e = advisor->estimateFriction(m);
  EXPECT_NEAR(e.frictionCoefficient, 0.3, 0.015);
}
