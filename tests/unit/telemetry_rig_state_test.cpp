// Rig state from the channels (docs/physics.md sec. 11) and the steady-window gate of the friction
// back-calculation, one case per state and per skip reason.
#include <gtest/gtest.h>

#include "annulus/telemetry/friction_window.hpp"
#include "annulus/telemetry/rig_state.hpp"

namespace annulus::telemetry {
namespace {

struct Rig {
  double bitDepth_m = 1000, holeDepth_m = 1000, block_m = 20, hookload_kN = 600;
  double rpm = 0, flow_L_min = 0, wob_kN = 0;
};

Frame frameOf(const Rig& r, std::int64_t t_ms) {
  Frame f;
  f.time_unix_ms = t_ms;
  f.channels = {{"DBTM", r.bitDepth_m, "m"}, {"DMEA", r.holeDepth_m, "m"},
                {"BPOS", r.block_m, "m"},    {"HKLA", r.hookload_kN, "kN"},
                {"RPMA", r.rpm, "rpm"},      {"MFIA", r.flow_L_min, "L/min"},
                {"WOBA", r.wob_kN, "kN"}};
  return f;
}

RigState stateOf(Rig r, Rig next) {
  Conditioner c(defaultTelemetryConfig().conditioning);
  RigStateDetector d(defaultTelemetryConfig().rigState);
  d.update(c.condition(frameOf(r, 0)));
  return d.update(c.condition(frameOf(next, 1000)));
}

RigState steady(Rig r) { return stateOf(r, r); }

TEST(TelemetryRigState, EachStateFromItsChannels) {
  EXPECT_EQ(steady({.rpm = 120, .flow_L_min = 50, .wob_kN = 40}), RigState::RotaryDrilling);
  EXPECT_EQ(steady({.rpm = 0, .flow_L_min = 50, .wob_kN = 40}), RigState::Sliding);
  EXPECT_EQ(steady({.holeDepth_m = 1010, .rpm = 120, .flow_L_min = 50}),
            RigState::RotatingOffBottom);
  EXPECT_EQ(steady({.holeDepth_m = 1010, .flow_L_min = 50}), RigState::Circulating);
  EXPECT_EQ(steady({.holeDepth_m = 1010}), RigState::Idle);
  EXPECT_EQ(steady({.hookload_kN = 100}), RigState::InSlips);
  // Bit 0.5 m deeper after 1 s: tripping in; shallower: tripping out.
  EXPECT_EQ(
      stateOf({.bitDepth_m = 900, .holeDepth_m = 1000}, {.bitDepth_m = 900.5, .holeDepth_m = 1000}),
      RigState::TrippingIn);
  EXPECT_EQ(
      stateOf({.bitDepth_m = 900, .holeDepth_m = 1000}, {.bitDepth_m = 899.5, .holeDepth_m = 1000}),
      RigState::TrippingOut);
}

TEST(TelemetryRigState, BlockMotionStandsInForBitDepth) {
  Conditioner c(defaultTelemetryConfig().conditioning);
  RigStateDetector d(defaultTelemetryConfig().rigState);
  auto only = [](double block_m, std::int64_t t) {
    Frame f;
    f.time_unix_ms = t;
    f.channels = {{"BPOS", block_m, "m"}, {"HKLA", 600, "kN"}};
    return f;
  };
  d.update(c.condition(only(20, 0)));
  EXPECT_EQ(d.update(c.condition(only(19, 1000))), RigState::TrippingIn);  // block down: bit in
  EXPECT_NEAR(*d.bitSpeed_m_s(), 1.0, 1e-12);
}

TEST(TelemetryRigState, NothingUsableIsUnknown) {
  Conditioner c(defaultTelemetryConfig().conditioning);
  RigStateDetector d(defaultTelemetryConfig().rigState);
  Frame f;
  f.channels = {{"RPMA", -999.25, "rpm"}, {"SPPA", 5000, "kPa"}};
  EXPECT_EQ(d.update(c.condition(f)), RigState::Unknown);
  EXPECT_STREQ(toString(RigState::RotatingOffBottom), "ROTATING_OFF_BOTTOM");
}

WindowSample sample(RigState s, double rpm, double torque) {
  WindowSample w;
  w.state = s;
  w.rotarySpeed_rpm = rpm;
  w.torque_Nm = torque;
  w.feedForce_N = 1000;
  return w;
}

TEST(TelemetryFrictionWindow, EstimatesOncePerSteadyWindowWithTheMeans) {
  FrictionWindow w({.frames = 3, .maxRpmVariation = 0.05, .maxTorqueVariation = 0.1});
  EXPECT_EQ(w.add(sample(RigState::RotaryDrilling, 100, 500)).skippedReason,
            "steady window filling: 1 of 3 frames");
  EXPECT_FALSE(w.add(sample(RigState::RotaryDrilling, 101, 510)).estimate);
  const WindowVerdict v = w.add(sample(RigState::RotaryDrilling, 102, 520));
  ASSERT_TRUE(v.estimate);
  EXPECT_TRUE(v.onBottom);
  EXPECT_DOUBLE_EQ(v.meanRotarySpeed_rpm, 101.0);
  EXPECT_DOUBLE_EQ(v.meanTorque_Nm, 510.0);
  EXPECT_FALSE(w.add(sample(RigState::RotaryDrilling, 102, 520)).estimate);  // a new window
}

TEST(TelemetryFrictionWindow, SaysWhyItSkips) {
  FrictionWindow w({.frames = 2, .maxRpmVariation = 0.05, .maxTorqueVariation = 0.1});
  EXPECT_NE(w.add(sample(RigState::Sliding, 0, 500)).skippedReason.find("rig state SLIDING"),
            std::string::npos);
  WindowSample noTorque = sample(RigState::RotatingOffBottom, 100, 0);
  noTorque.torque_Nm.reset();
  EXPECT_NE(w.add(noTorque).skippedReason.find("torque (TQA)"), std::string::npos);
  w.add(sample(RigState::RotatingOffBottom, 100, 500));
  const WindowVerdict v = w.add(sample(RigState::RotatingOffBottom, 130, 500));
  EXPECT_FALSE(v.estimate);
  EXPECT_NE(v.skippedReason.find("not steady: rotary speed varies 26.1 %"), std::string::npos)
      << v.skippedReason;
  // The window slides: a steady pair after the jump estimates, off bottom (no bit torque).
  const WindowVerdict next = w.add(sample(RigState::RotatingOffBottom, 131, 505));
  EXPECT_TRUE(next.estimate);
  EXPECT_FALSE(next.onBottom);
}

}  // namespace
}  // namespace annulus::telemetry
