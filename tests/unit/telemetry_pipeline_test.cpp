// The per-frame telemetry pipeline on the shipped slim-hole model: every frame answered, issues
// carried to the next advisory, friction back-calculated on steady windows only.
#include <gtest/gtest.h>

#include "annulus/advisory/advisor.hpp"
#include "annulus/core/error.hpp"
#include "annulus/telemetry/pipeline.hpp"

namespace annulus::telemetry {
namespace {

const Advisor& advisor() {
  static const auto a = Advisor::fromFile(ANNULUS_SOURCE_DIR "/models/slimhole-76mm/model.json");
  return *a;
}

StreamSettings settings() {
  StreamSettings s;
  s.base.rotarySpeed_rpm = 300;
  s.base.flowRate_L_min = 50;
  s.base.density_kg_m3 = 1200;
  s.base.kinematicViscosity_m2_s = 1e-5;
  s.base.pumpPressure_Pa = 2e6;
  return s;
}

// Off bottom, rotating at `rpm`, with the torque the model predicts at friction mu.
Frame rotating(std::int64_t t_ms, double rpm, double torque_Nm) {
  Frame f;
  f.time_unix_ms = t_ms;
  f.channels = {{"RPMA", rpm, "rpm"}, {"TQA", torque_Nm / 1e3, "kN.m"},
                {"WOBA", 0.0, "kN"},  {"MFIA", 50.0, "L/min"},
                {"DBTM", 990.0, "m"}, {"DMEA", 1000.0, "m"},
                {"HKLA", 400.0, "kN"}};
  return f;
}

double modelTorque(double rpm, double mu) {
  OperatingPoint p = settings().base;
  p.rotarySpeed_rpm = rpm;
  p.frictionCoefficient = mu;
  return advisor().predict(p).frictionTorque_Nm.mean;
}

TEST(TelemetryPipeline, RecoversTheFrictionCoefficientOnASteadyOffBottomWindow) {
  Pipeline pipe(defaultTelemetryConfig(), settings());
  const double torque = modelTorque(400, 0.25);
  std::optional<advisory::FrictionEstimate> est;
  for (int i = 0; i < 10; ++i) {
    const Advisory a = pipe.process(rotating(1000 * i, 400, torque), advisor());
    ASSERT_TRUE(a.emitted);
    ASSERT_TRUE(a.prediction.has_value()) << a.predictionError;
    EXPECT_EQ(a.rigState, RigState::RotatingOffBottom);
    if (i < 9) {
      EXPECT_NE(a.friction.skippedReason.find("filling"), std::string::npos);
    }
    est = a.friction.latest;
  }
  ASSERT_TRUE(est.has_value());
  EXPECT_NEAR(est->frictionCoefficient, 0.25, 0.01);
  EXPECT_NEAR(pipe.process(rotating(10'000, 400, torque), advisor()).point.rotarySpeed_rpm, 400,
              1e-9);
}

TEST(TelemetryPipeline, AGlitchIsAnIssueTheHeldValueIsUsedAndTheFrameIsAnswered) {
  Pipeline pipe(defaultTelemetryConfig(), settings());
  pipe.process(rotating(0, 400, 500), advisor());
  Frame bad = rotating(1000, -400, 500);
  bad.channels.push_back({"MDIA", 5.56, "g/cm3"});
  bad.channels.push_back({"PV", 1e-300, "cP"});
  const Advisory a = pipe.process(bad, advisor());
  ASSERT_TRUE(a.prediction.has_value()) << a.predictionError;
  EXPECT_DOUBLE_EQ(a.point.rotarySpeed_rpm, 400.0);         // held
  EXPECT_DOUBLE_EQ(a.point.density_kg_m3, 1200.0);          // base point
  EXPECT_DOUBLE_EQ(a.point.kinematicViscosity_m2_s, 1e-5);  // base point
  ASSERT_EQ(a.issues.size(), 3u);
  for (const auto& i : a.issues) EXPECT_EQ(i.reason, IssueReason::Implausible) << i.mnemonic;
  // The held speed keeps the window going: frame 2 of 10.
  EXPECT_NE(a.friction.skippedReason.find("2 of 10"), std::string::npos)
      << a.friction.skippedReason;
}

TEST(TelemetryPipeline, FramesBetweenAdvisoriesPassTheirIssuesOn) {
  StreamSettings s = settings();
  s.interval_s = 2.5;
  Pipeline pipe(defaultTelemetryConfig(), s);
  std::vector<Advisory> out;
  for (int i = 0; i < 6; ++i) {
    Frame f = rotating(1000 * i, 400, 500);
    if (i == 1 || i == 2) f.channels.push_back({"WOBA", std::nullopt, "kN"});
    out.push_back(pipe.process(f, advisor()));
  }
  EXPECT_TRUE(out[0].emitted);
  EXPECT_FALSE(out[1].emitted);
  EXPECT_FALSE(out[2].emitted);
  ASSERT_TRUE(out[3].emitted);
  // Frames 1 and 2 each sent WOBA twice (the second an empty duplicate): both listed at t = 3 s.
  EXPECT_EQ(out[3].issues.size(), 2u);
  EXPECT_EQ(out[3].framesReceived, 4u);
  EXPECT_FALSE(out[5].emitted);
}

// The plausibility floor of PV (0.5 cP) with the densest plausible mud keeps the viscosity the
// model gets (PV / rho = 1.9e-7 m2/s) where it still answers with finite numbers.
TEST(TelemetryPipeline, TheLowestPlausibleViscosityStillGetsAFiniteAnswer) {
  Pipeline pipe(defaultTelemetryConfig(), settings());
  Frame f = rotating(0, 400, 500);
  f.channels.push_back({"PV", 0.5, "cP"});
  f.channels.push_back({"MDIA", 2700, "kg/m3"});
  const Advisory a = pipe.process(f, advisor());
  ASSERT_TRUE(a.prediction.has_value()) << a.predictionError;
  EXPECT_NEAR(a.point.kinematicViscosity_m2_s, 0.5e-3 / 2700, 1e-15);
  EXPECT_TRUE(firstNonFiniteField(*a.prediction).empty());
  EXPECT_TRUE(a.issues.empty());
}

TEST(TelemetryPipeline, MalformedSettingsAreTheOnlyError) {
  StreamSettings s = settings();
  s.interval_s = -1;
  EXPECT_THROW(Pipeline p(defaultTelemetryConfig(), s), InputError);
  s = settings();
  s.base.density_kg_m3 = -5;
  EXPECT_THROW(Pipeline p(defaultTelemetryConfig(), s), InputError);
}

}  // namespace
}  // namespace annulus::telemetry
