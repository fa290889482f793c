// Channel conditioning (docs/rig-data.md "Conditioning rules"): nulls, units, plausibility,
// duplicates, aliases, hold-last-good and the issue cap, one case each.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "annulus/telemetry/conditioner.hpp"
#include "annulus/units/units.hpp"

namespace annulus::telemetry {
namespace {

Frame frame(std::int64_t t_ms, std::vector<RawChannel> channels) {
  Frame f;
  f.time_unix_ms = t_ms;
  f.channels = std::move(channels);
  return f;
}

std::size_t at(const char* m) { return *channelIndex(m); }

Conditioner defaults() {
  return Conditioner(defaultTelemetryConfig().conditioning,
                     defaultTelemetryConfig().maxIssuesPerAdvisory);
}

TEST(TelemetryConditioner, EveryNullKindIsAnIssueAndNeverAValue) {
  Conditioner c = defaults();
  const ConditionedFrame f = c.condition(frame(0, {{"RPMA", -999.25, "rpm"},
                                                   {"WOBA", std::nullopt, "kN"},
                                                   {"TQA", std::nan(""), "kN.m"},
                                                   {"MFIA", -9999.0, "L/min"},
                                                   {"SPPA", 1000.0, "kPa", true}}));
  ASSERT_EQ(f.issues.size(), 5u);
  for (const ChannelIssue& i : f.issues) EXPECT_EQ(i.reason, IssueReason::Null) << i.mnemonic;
  EXPECT_FALSE(f.issues[1].value.has_value());  // empty sample
  EXPECT_FALSE(f.issues[2].value.has_value());  // NaN never goes out as a number
  EXPECT_EQ(*f.issues[0].value, -999.25);
  for (const char* m : {"RPMA", "WOBA", "TQA", "MFIA", "SPPA"})
    EXPECT_FALSE(f.value_SI[at(m)]) << m;
}

TEST(TelemetryConditioner, ConfiguredNullValuesReplaceTheDefaults) {
  TelemetryConfig cfg = telemetryConfigFromText("null_values: [-1]", "t");
  Conditioner c(cfg.conditioning);
  const ConditionedFrame f =
      c.condition(frame(0, {{"RPMA", -1.0, "rpm"}, {"WOBA", -999.25, "kN"}}));
  ASSERT_EQ(f.issues.size(), 2u);
  EXPECT_EQ(f.issues[0].reason, IssueReason::Null);
  // -999.25 is no longer a sentinel, so it is an implausible WOB instead.
  EXPECT_EQ(f.issues[1].reason, IssueReason::Implausible);
}

TEST(TelemetryConditioner, MassUnitsOnForceChannelsReadAsWeight) {
  Conditioner c = defaults();
  const ConditionedFrame f = c.condition(
      frame(0, {{"WOBA", 10.0, "t"}, {"HKLA", 50000.0, "kg"}, {"GS_HKLD", 1.0, "klbm"}}));
  EXPECT_NEAR(*f.value_SI[at("WOBA")], 10.0 * 1000.0 * 9.80665, 1e-9);
  EXPECT_NEAR(*f.value_SI[at("HKLA")], 50000.0 * 9.80665, 1e-9);
  // GS_HKLD is an alias of HKLA: the second hookload in the frame is a duplicate.
  ASSERT_EQ(f.issues.size(), 1u);
  EXPECT_EQ(f.issues[0].reason, IssueReason::Duplicate);
  EXPECT_EQ(f.issues[0].mnemonic, "GS_HKLD");
  EXPECT_NEAR(units::channelToSI("HKLA", 1.0, "klbm"), 453.59237 * 9.80665, 1e-9);
}

TEST(TelemetryConditioner, UnknownUnitsAndImplausibleValuesAreRejectedWithTheirReason) {
  Conditioner c = defaults();
  const ConditionedFrame f = c.condition(frame(0, {{"RPMA", -60.0, "rpm"},
                                                   {"MDIA", 5.56, "g/cm3"},
                                                   {"TQA", 2.0, "furlong"},
                                                   {"WOBA", 3.0, "rpm"},
                                                   {"PV", 1e-300, "cP"}}));
  ASSERT_EQ(f.issues.size(), 5u);
  EXPECT_EQ(f.issues[0].reason, IssueReason::Implausible);
  EXPECT_NE(f.issues[0].detail.find("[0, 1000] rpm"), std::string::npos) << f.issues[0].detail;
  EXPECT_EQ(f.issues[1].reason, IssueReason::Implausible);
  EXPECT_NE(f.issues[1].detail.find("2700"), std::string::npos) << f.issues[1].detail;
  EXPECT_EQ(f.issues[2].reason, IssueReason::UnknownUnit);
  EXPECT_EQ(f.issues[3].reason, IssueReason::UnknownUnit);
  EXPECT_NE(f.issues[3].detail.find("rotary speed unit"), std::string::npos) << f.issues[3].detail;
  // Below what the model can honour (PV 1e-300 cP) is implausible, not an error later on.
  EXPECT_EQ(f.issues[4].reason, IssueReason::Implausible);
  for (std::size_t i = 0; i < channelCount(); ++i) EXPECT_FALSE(f.value_SI[i]) << i;
}

TEST(TelemetryConditioner, SmallNegativeDriftWithinTheDeadbandReadsAsZero) {
  Conditioner c = defaults();
  const ConditionedFrame f =
      c.condition(frame(0, {{"WOBA", -2.0, "kN"}, {"MFIA", -25.0, "L/min"}}));
  EXPECT_EQ(*f.value_SI[at("WOBA")], 0.0);  // deadband 5 kN
  ASSERT_EQ(f.issues.size(), 1u);           // deadband 20 L/min: -25 is implausible
  EXPECT_EQ(f.issues[0].mnemonic, "MFIA");
}

TEST(TelemetryConditioner, HoldsTheLastGoodValueForTheHoldTimeThenReportsStale) {
  Conditioner c = defaults();  // hold 30 s
  c.condition(frame(0, {{"RPMA", 120.0, "rpm"}}));
  const auto glitch = c.condition(frame(10'000, {{"RPMA", -50.0, "rpm"}}));
  EXPECT_FALSE(glitch.fresh[at("RPMA")]);
  EXPECT_NEAR(units::fromSI(*glitch.value_SI[at("RPMA")], "rpm", units::Quantity::RotarySpeed),
              120.0, 1e-9);
  const auto missing = c.condition(frame(29'000, {}));
  EXPECT_TRUE(missing.value_SI[at("RPMA")].has_value());
  EXPECT_TRUE(missing.issues.empty());
  const auto lapsed = c.condition(frame(31'000, {}));
  EXPECT_FALSE(lapsed.value_SI[at("RPMA")].has_value());
  ASSERT_EQ(lapsed.issues.size(), 1u);
  EXPECT_EQ(lapsed.issues[0].reason, IssueReason::Stale);
  EXPECT_EQ(lapsed.issues[0].mnemonic, "RPMA");
  EXPECT_TRUE(c.condition(frame(32'000, {})).issues.empty());  // once per lapse
  const auto back = c.condition(frame(33'000, {{"RPMA", 90.0, "rpm"}}));
  EXPECT_TRUE(back.fresh[at("RPMA")]);
}

TEST(TelemetryConditioner, FramesWithoutTimeHoldForAFrameCount) {
  TelemetryConfig cfg = telemetryConfigFromText("hold_last_good_frames: 2", "t");
  Conditioner c(cfg.conditioning);
  Frame good;
  good.channels = {{"RPMA", 100.0, "rpm"}};
  c.condition(good);
  EXPECT_TRUE(c.condition(Frame{}).value_SI[at("RPMA")]);
  EXPECT_TRUE(c.condition(Frame{}).value_SI[at("RPMA")]);
  EXPECT_FALSE(c.condition(Frame{}).value_SI[at("RPMA")]);
}

TEST(TelemetryConditioner, VendorAliasesComeFromTheMap) {
  TelemetryConfig cfg = telemetryConfigFromText("aliases: {XX_TORQUE: TQA}", "t");
  Conditioner c(cfg.conditioning);
  const auto f = c.condition(frame(0, {{"XX_TORQUE", 3.0, "kN.m"}, {"GS_RPM", 60.0, "rpm"}}));
  EXPECT_NEAR(*f.value_SI[at("TQA")], 3000.0, 1e-9);
  EXPECT_TRUE(f.value_SI[at("RPMA")]);  // the default aliases stay
  EXPECT_TRUE(f.issues.empty());
}

TEST(TelemetryConditioner, FiftyThousandUnknownMnemonicsGiveABoundedIssueList) {
  Conditioner c = defaults();
  Frame f;
  f.time_unix_ms = 0;
  for (int i = 0; i < 50'000; ++i) {
    RawChannel c{"X", 1.0, "rpm"};
    c.mnemonic += std::to_string(i);
    f.channels.push_back(c);
  }
  f.channels.push_back({"RPMA", 100.0, "rpm"});
  const auto out = c.condition(f);
  EXPECT_EQ(out.issues.size(), 20u);
  EXPECT_EQ(out.issuesOmitted, 49'980u);
  EXPECT_EQ(out.issues[0].reason, IssueReason::UnknownMnemonic);
  EXPECT_TRUE(out.fresh[at("RPMA")]);
  // Reported once per stream: the remembered names (a bounded set) stay quiet afterwards.
  const auto again = c.condition(f);
  EXPECT_LT(again.issues.size() + again.issuesOmitted, 50'000u);
}

}  // namespace
}  // namespace annulus::telemetry
