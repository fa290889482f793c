// Telemetry settings as data: the shipped defaults file equals the compiled-in text, and bad
// files are InputError naming the key path.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "annulus/core/error.hpp"
#include "annulus/telemetry/config.hpp"

namespace annulus::telemetry {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    telemetryConfigFromText(yaml, "map.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TelemetryConfig, ShippedDefaultsFileEqualsTheCompiledInDefaults) {
  std::ifstream in(ANNULUS_SOURCE_DIR "/models/telemetry/rig-defaults.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), defaultTelemetryYaml());
  const TelemetryConfig& c = defaultTelemetryConfig();
  EXPECT_EQ(c.conditioning.aliases.at("GS_TQA"), "TQA");
  EXPECT_EQ(c.conditioning.aliases.at("GS_CDIA"), "MDIA");
  EXPECT_DOUBLE_EQ(c.conditioning.ranges.at("MDIA").hi_SI, 2700.0);
  EXPECT_DOUBLE_EQ(c.conditioning.ranges.at("TQA").hi_SI, 150e3);
  EXPECT_DOUBLE_EQ(c.conditioning.ranges.at("PV").lo_SI, 0.5e-3);
  EXPECT_EQ(c.conditioning.nullValues.size(), 2u);
  EXPECT_EQ(c.friction.frames, 10);
  EXPECT_EQ(c.maxIssuesPerAdvisory, 20u);
}

TEST(TelemetryConfig, OverridesKeepTheOtherDefaults) {
  const TelemetryConfig c = telemetryConfigFromText(
      "ranges: {MDIA: {min: 1, max: 2, unit: g/cm3}}\nrig_state: {rotating_rpm: 10}", "m");
  EXPECT_DOUBLE_EQ(c.conditioning.ranges.at("MDIA").lo_SI, 1000.0);
  EXPECT_DOUBLE_EQ(c.conditioning.ranges.at("MDIA").hi_SI, 2000.0);
  EXPECT_DOUBLE_EQ(c.rigState.rotating_rpm, 10.0);
  EXPECT_DOUBLE_EQ(c.rigState.onBottomWob_N, 5000.0);
  EXPECT_EQ(c.conditioning.aliases.at("GS_TQA"), "TQA");
}

TEST(TelemetryConfig, BadFilesNameTheKey) {
  EXPECT_NE(errorOf("aliases: {GS_X: NOPE}").find("map.yaml: aliases.GS_X"), std::string::npos);
  EXPECT_NE(errorOf("ranges: {MDIA: {min: 3, max: 1, unit: kg/m3}}").find("ranges.MDIA"),
            std::string::npos);
  EXPECT_NE(errorOf("ranges: {TQA: {min: 0, max: 1, unit: psi}}").find("torque unit"),
            std::string::npos);
  EXPECT_NE(errorOf("rig_state: {rotating_rpm: -3}").find("rig_state.rotating_rpm"),
            std::string::npos);
  EXPECT_NE(errorOf("colour: red").find("colour"), std::string::npos);
  EXPECT_NE(errorOf("friction: {window_frames: abc}").find("not a number"), std::string::npos);
  EXPECT_NE(errorOf("[unclosed").find("not valid YAML"), std::string::npos);
}

}  // namespace
}  // namespace annulus::telemetry
