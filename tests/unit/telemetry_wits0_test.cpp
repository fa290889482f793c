// WITS Level 0 codec: packets across arbitrary read boundaries, header lines and garbage, the
// record 01 map in both unit sets, and advice packets that parse back.
#include <gtest/gtest.h>

#include "annulus/advisory/advisor.hpp"
#include "annulus/core/error.hpp"
#include "annulus/telemetry/wits0.hpp"
#include "annulus/units/units.hpp"

namespace annulus::telemetry {
namespace {

const std::string kPacket =
    "&&\r\n01081500.25\r\n0110 1500.30\r\n0114120.5\r\n0118 2.75\r\n0120300\r\n0130 55\r\n!!\r\n";

TEST(TelemetryWits0, DecodesAPacketSplitAtEveryByte) {
  Wits0Decoder whole;
  const auto ref = whole.feed(kPacket);
  ASSERT_EQ(ref.size(), 1u);
  ASSERT_EQ(ref[0].items.size(), 6u);
  EXPECT_EQ(ref[0].items[1].code, 110);
  EXPECT_EQ(ref[0].items[1].value, "1500.30");
  for (std::size_t cut = 1; cut < kPacket.size(); ++cut) {
    Wits0Decoder d;
    auto a = d.feed(std::string_view(kPacket).substr(0, cut));
    auto b = d.feed(std::string_view(kPacket).substr(cut));
    a.insert(a.end(), b.begin(), b.end());
    ASSERT_EQ(a.size(), 1u) << cut;
    ASSERT_EQ(a[0].items.size(), 6u) << cut;
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(a[0].items[i].value, ref[0].items[i].value);
  }
}

TEST(TelemetryWits0, SkipsHeadersAndGarbageAndLosesNoCompletePacket) {
  Wits0Decoder d;
  const std::string feed = "EDR WITS SERVER v2.1\r\nwaiting...\r\n" + kPacket + "\x07\x07junk\r\n" +
                           "&&\r\n0120 ok-ish\r\nnot an item\r\n0121 2000\r\n!!\r\n" +
                           "&&\r\n0120 100\r\n" /* cut: no !! */ + kPacket +
                           std::string(5000, 'x') + "\r\n" + kPacket;
  const auto packets = d.feed(feed);
  ASSERT_EQ(packets.size(), 4u);
  EXPECT_EQ(packets[1].items.size(), 2u);  // "not an item" dropped, the rest kept
  EXPECT_EQ(packets[1].items[0].value, "ok-ish");
  EXPECT_EQ(d.malformedLines(), 2u);  // "not an item" and the packet cut short
  EXPECT_EQ(d.skippedLines(), 4u);    // two header lines, the junk, the long line
}

TEST(TelemetryWits0, EncodeDecodeRoundTrip) {
  const std::string s = encodeWits0({{141, "1.234"}, {145, "250.0"}});
  EXPECT_EQ(s, "&&\r\n01411.234\r\n0145250.0\r\n!!\r\n");
  Wits0Decoder d;
  const auto p = d.feed(s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].items[1].code, 145);
}

TEST(TelemetryWits0, RecordOneMapsInBothUnitSets) {
  const Wits0Map metric = defaultWits0Map(Wits0Units::Metric);
  const Wits0Map us = defaultWits0Map(Wits0Units::Us);
  EXPECT_EQ(metric.size(), 10u);
  EXPECT_EQ(metric.at(118).mnemonic, "TQA");
  EXPECT_EQ(metric.at(118).unit, "kN.m");
  EXPECT_EQ(us.at(118).unit, "kft.lbf");
  EXPECT_EQ(metric.at(114).unit, "kdaN");
  EXPECT_EQ(us.at(121).unit, "psi");
  EXPECT_EQ(us.at(130).unit, "galUS/min");
  Wits0Decoder d;
  const Frame f = toFrame(d.feed(kPacket).at(0), metric, 1000);
  ASSERT_EQ(f.channels.size(), 6u);
  EXPECT_EQ(f.channels[2].mnemonic, "HKLA");
  EXPECT_NEAR(units::channelToSI("HKLA", *f.channels[2].value, f.channels[2].unit), 1.205e6, 1e-6);
  const Wits0Map custom = wits0MapFromText("{\"0140\": MDIA}", Wits0Units::Us, "map.yaml");
  EXPECT_EQ(custom.at(140).unit, "lbm/galUS");
  EXPECT_THROW(wits0MapFromText("{\"01x0\": MDIA}", Wits0Units::Us, "m"), InputError);
  EXPECT_THROW(wits0MapFromText("{\"0140\": NOPE}", Wits0Units::Us, "m"), InputError);
}

TEST(TelemetryWits0, AdvicePacketsCarryThePredictionInTheEdrsUnits) {
  const auto advisor = Advisor::fromFile(ANNULUS_SOURCE_DIR "/models/slimhole-76mm/model.json");
  StreamSettings s;
  s.base.rotarySpeed_rpm = 300;
  s.base.flowRate_L_min = 50;
  Pipeline pipe(defaultTelemetryConfig(), s);
  Wits0Decoder d;
  const Advisory a =
      pipe.process(toFrame(d.feed(kPacket).at(0), defaultWits0Map(Wits0Units::Us), 0), *advisor);
  ASSERT_TRUE(a.prediction.has_value()) << a.predictionError;
  const std::map<int, AdviceField> items = {{141, AdviceField::PredictedTorque},
                                            {142, AdviceField::PredictedTorqueSigma},
                                            {143, AdviceField::FrictionEstimate},
                                            {144, AdviceField::ResonanceRiskLevel},
                                            {145, AdviceField::RecommendedRpm}};
  Wits0Decoder back;
  const auto p = back.feed(encodeAdvice(a, items, Wits0Units::Us));
  ASSERT_EQ(p.size(), 1u);
  ASSERT_EQ(p[0].items.size(), 4u);  // no friction estimate yet: left out
  EXPECT_EQ(p[0].items[0].code, 141);
  const double kftlbf =
      units::fromSI(a.prediction->frictionTorque_Nm.mean, "kft.lbf", units::Quantity::Torque);
  EXPECT_NEAR(std::stod(p[0].items[0].value), kftlbf, 5e-4);
  const int level = std::stoi(p[0].items[2].value);
  EXPECT_GE(level, 1);
  EXPECT_LE(level, 3);
  EXPECT_GE(std::stod(p[0].items[3].value), 0.0);
  EXPECT_TRUE(adviceFieldNamed("recommended_rpm").has_value());
  EXPECT_FALSE(adviceFieldNamed("colour").has_value());
}

}  // namespace
}  // namespace annulus::telemetry
