// The well-aware friction estimate (docs/torque-drag.md sec. 12): surface figures generated from
// the soft-string model at a known friction are estimated back, directly and through the
// telemetry pipeline (rotating off bottom from TQA, tripping out from HKLA); without a well the
// advisory says so.
#include <gtest/gtest.h>

#include "annulus/advisory/advisor.hpp"
#include "annulus/telemetry/pipeline.hpp"
#include "annulus/well/surface_friction.hpp"

namespace annulus::well {
namespace {

const Advisor& advisor() {
  static const auto a = Advisor::fromFile(ANNULUS_SOURCE_DIR "/models/slimhole-76mm/model.json");
  return *a;
}

std::shared_ptr<const Well> jWell() {
  static const auto w =
      std::make_shared<const Well>(loadWellFile(ANNULUS_SOURCE_DIR "/models/wells/j-well.yaml"));
  return w;
}

// The soft-string figure at bit depth d with the given cased and open-hole friction.
OperationResult figure(const Well& w, OperationKind k, double d, double cased, double open) {
  Operation op;
  op.kind = k;
  op.casedFriction = cased;
  op.openFriction = open;
  return solve(buildGrid(w, Trajectory(w.survey), d), op, false);
}

TEST(WellSurfaceFriction, EachFigureGeneratedAtAKnownOpenHoleFrictionIsEstimatedBack) {
  const Well& w = *jWell();
  for (OperationKind k :
       {OperationKind::PickUp, OperationKind::SlackOff, OperationKind::RotatingOffBottom}) {
    const OperationResult r = figure(w, k, 2500.0, 0.20, 0.27);
    const bool torque = k == OperationKind::RotatingOffBottom;
    SurfaceQuery q;
    q.kind = k;
    q.bitDepth_m = 2500.0;
    q.rotarySpeed_rpm = torque ? 80.0 : 0.0;
    const double measured = torque ? r.surfaceTorque_Nm : r.hookload_N;
    const SurfaceFrictionEstimate e =
        estimateSurfaceFriction(w, nullptr, q, measured, 0.01 * measured);
    EXPECT_TRUE(e.openHole) << toString(k);
    EXPECT_NEAR(e.friction, 0.27, 1e-4) << toString(k);
    EXPECT_DOUBLE_EQ(e.heldFriction, 0.20) << toString(k);
    EXPECT_GT(e.sigma, 0.0) << toString(k);
    EXPECT_LT(e.sigma, 0.05) << toString(k);
    EXPECT_FALSE(e.atBound) << toString(k);
    // The expectation is at the well file's 0.30 in open hole, so it differs from the figure.
    EXPECT_GT(std::abs(e.expected.figure() - measured), 1e-3 * measured) << toString(k);
    EXPECT_NE(e.note.find("open-hole friction 0.27"), std::string::npos) << e.note;
  }
}

TEST(WellSurfaceFriction, InCasedHoleTheCasedCoefficientIsEstimatedAndTheSigmaScalesWithNoise) {
  const Well& w = *jWell();
  const double hook = figure(w, OperationKind::PickUp, 1200.0, 0.16, 0.30).hookload_N;
  SurfaceQuery q;
  q.kind = OperationKind::PickUp;
  q.bitDepth_m = 1200.0;
  const SurfaceFrictionEstimate a = estimateSurfaceFriction(w, nullptr, q, hook, 1000.0);
  const SurfaceFrictionEstimate b = estimateSurfaceFriction(w, nullptr, q, hook, 4000.0);
  EXPECT_FALSE(a.openHole);
  EXPECT_NEAR(a.friction, 0.16, 1e-4);
  EXPECT_NEAR(b.sigma / a.sigma, 4.0, 0.05);  // linear near the optimum
  // A hookload no friction in [0, 1] reaches lands on the bound and says so.
  const SurfaceFrictionEstimate c = estimateSurfaceFriction(w, nullptr, q, 10.0 * hook, 1000.0);
  EXPECT_TRUE(c.atBound);
  EXPECT_NE(c.note.find("at the bound"), std::string::npos) << c.note;
}

TEST(WellSurfaceFriction, TheSlimHoleSectionComesFromTheSurrogateAndAddsItsTorqueAndSigma) {
  const Well w = loadWellFile(ANNULUS_SOURCE_DIR "/models/wells/slimhole-horizontal.yaml");
  SurfaceQuery q;
  q.kind = OperationKind::Drilling;
  q.bitDepth_m = 770.0;
  q.rotarySpeed_rpm = 600.0;
  q.weightOnBit_N = 10e3;
  q.bitTorque_Nm = 100.0;
  q.conditions = sectionConditions(advisor());
  const SurfaceExpectation e = expectedAtSurface(w, &advisor(), q);
  ASSERT_TRUE(e.sectionFromSurrogate) << e.sectionNote;
  ASSERT_TRUE(e.section.has_value());
  EXPECT_NEAR(e.section->topMd_m, 750.0, 1e-6);
  EXPECT_GT(e.surfaceTorqueSigma_Nm, 0.0);
  EXPECT_DOUBLE_EQ(e.bitTorque_Nm, 100.0);
  // Surface = soft-string above + section + bit: more than the section and the bit alone.
  EXPECT_GT(e.surfaceTorque_Nm, e.section->torque_Nm + 100.0);
  // Without a model the same well is soft-string throughout, and says so.
  const SurfaceExpectation s = expectedAtSurface(w, nullptr, q);
  EXPECT_FALSE(s.sectionFromSurrogate);
  EXPECT_NE(s.sectionNote.find("no model"), std::string::npos);
  // A bit below the hole is refused naming the field.
  q.bitDepth_m = 900.0;
  try {
    expectedAtSurface(w, nullptr, q);
    FAIL() << "no error";
  } catch (const InputError& err) {
    EXPECT_EQ(err.problems().front().path, "bit_depth_m");
  }
}

// --- through the telemetry pipeline ---------------------------------------------------------

telemetry::Frame frame(std::int64_t t_ms, double bit_m, double rpm, double torque_Nm,
                       double hook_N) {
  telemetry::Frame f;
  f.time_unix_ms = t_ms;
  f.channels = {{"RPMA", rpm, "rpm"},        {"TQA", torque_Nm / 1e3, "kN.m"},
                {"WOBA", 0.0, "kN"},         {"MFIA", 50.0, "L/min"},
                {"DBTM", bit_m, "m"},        {"DMEA", 2600.0, "m"},
                {"HKLA", hook_N / 1e3, "kN"}};
  return f;
}

telemetry::StreamSettings withWell(double blockWeight_N) {
  telemetry::StreamSettings s;
  s.base.rotarySpeed_rpm = 80;
  s.base.flowRate_L_min = 50;
  s.base.density_kg_m3 = 1200;
  s.well = jWell();
  s.blockWeight_N = blockWeight_N;
  return s;
}

TEST(WellSurfaceFriction, PipelineRotatingOffBottomEstimatesTheWellsFrictionFromTqa) {
  const Well& w = *jWell();
  const double torque =
      figure(w, OperationKind::RotatingOffBottom, 2500.0, 0.20, 0.35).surfaceTorque_Nm;
  telemetry::Pipeline pipe(telemetry::defaultTelemetryConfig(), withWell(0.0));
  telemetry::Advisory a;
  for (int i = 0; i < 10; ++i)
    a = pipe.process(frame(1000 * i, 2500.0, 80.0, torque, 1e6), advisor());
  EXPECT_EQ(a.rigState, telemetry::RigState::RotatingOffBottom);
  EXPECT_EQ(a.wellName, "j-well");
  ASSERT_TRUE(a.friction.latest.has_value()) << a.friction.skippedReason;
  // The steady window has no spread: its sigma is the 1 % floor; the estimate is exact to 1e-3.
  EXPECT_NEAR(a.friction.latest->frictionCoefficient, 0.35, 1e-3);
  ASSERT_TRUE(a.friction.wellPoint.has_value());
  EXPECT_EQ(a.friction.wellPoint->operation, "rotating_off_bottom");
  EXPECT_TRUE(a.friction.wellPoint->openHole);
  EXPECT_NEAR(a.friction.wellPoint->bitDepth_m, 2500.0, 1e-9);
  // The advisory carries the well's expected torque at the file's friction (0.30 open hole).
  ASSERT_TRUE(a.well.has_value());
  EXPECT_TRUE(a.well->torque);
  EXPECT_NEAR(a.well->expected,
              figure(w, OperationKind::RotatingOffBottom, 2500.0, 0.20, 0.30).surfaceTorque_Nm,
              1e-6 * torque);
  ASSERT_TRUE(a.well->measured.has_value());
  EXPECT_NEAR(*a.well->measured, torque, 1e-6 * torque);
  for (const std::string& n : a.notes) EXPECT_EQ(n.find("no well configured"), std::string::npos);
}

TEST(WellSurfaceFriction, PipelineTrippingOutEstimatesFromHookloadMinusTheBlock) {
  const Well& w = *jWell();
  const double block_N = 150e3;
  telemetry::Pipeline pipe(telemetry::defaultTelemetryConfig(), withWell(block_N));
  std::vector<double> estimates;
  for (int i = 0; i < 40; ++i) {
    const double bit = 2500.0 - 0.3 * i;  // pulling out at 0.3 m/s
    const double hook = figure(w, OperationKind::PickUp, bit, 0.20, 0.22).hookload_N + block_N;
    const telemetry::Advisory a = pipe.process(frame(1000 * i, bit, 0.0, 0.0, hook), advisor());
    if (i > 0) {
      EXPECT_EQ(a.rigState, telemetry::RigState::TrippingOut) << i;
    }
    if (a.friction.wellPoint) {
      EXPECT_EQ(a.friction.wellPoint->operation, "pick_up");
      estimates.push_back(a.friction.latest->frictionCoefficient);
    }
  }
  // Windows of 10 frames (the first frame has no speed yet): 3 estimates, each at the window's
  // mean depth and mean hookload, within 0.002 of the generating friction.
  ASSERT_EQ(estimates.size(), 3u);
  for (double e : estimates) EXPECT_NEAR(e, 0.22, 2e-3);
}

TEST(WellSurfaceFriction, WithoutAWellTheAdvisorySaysSoAndTrippingMakesNoEstimate) {
  telemetry::StreamSettings s = withWell(0.0);
  s.well = nullptr;
  s.base.rotarySpeed_rpm = 300;
  telemetry::Pipeline pipe(telemetry::defaultTelemetryConfig(), s);
  telemetry::Advisory a;
  for (int i = 0; i < 10; ++i)
    a = pipe.process(frame(1000 * i, 990.0, 300.0, 10.0, 4e5), advisor());
  EXPECT_TRUE(a.wellName.empty());
  EXPECT_FALSE(a.well.has_value());
  bool noted = false;
  for (const std::string& n : a.notes) noted |= n == telemetry::kNoWellNote;
  EXPECT_TRUE(noted);
  ASSERT_TRUE(a.friction.latest.has_value()) << a.friction.skippedReason;
  EXPECT_EQ(a.friction.latest->note.rfind("no well configured", 0), 0u) << a.friction.latest->note;
  EXPECT_FALSE(a.friction.wellPoint.has_value());
  const telemetry::Advisory t = pipe.process(frame(20'000, 900.0, 0.0, 0.0, 4e5), advisor());
  EXPECT_EQ(t.rigState, telemetry::RigState::TrippingOut);
  EXPECT_NE(t.friction.skippedReason.find("only while rotating"), std::string::npos);
}

}  // namespace
}  // namespace annulus::well
