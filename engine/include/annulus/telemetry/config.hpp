#pragma once
// Telemetry conditioning, rig-state and friction-window settings as data (YAML; the defaults are
// models/telemetry/rig-defaults.yaml, compiled in). docs/rig-data.md describes every key.
#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace annulus::telemetry {

// Plausible values of one channel, in SI. A value below lo by at most deadband_SI reads as lo
// (sensor zero drift, e.g. WOB -2 kN off bottom); anything else outside is implausible.
struct PlausibleRange {
  double lo_SI = 0.0;
  double hi_SI = 0.0;
  double deadband_SI = 0.0;
};

struct ConditioningConfig {
  std::vector<double> nullValues;                // sentinels; NaN and empty are always null
  std::map<std::string, std::string> aliases;    // vendor mnemonic -> canonical (GS_TQA -> TQA)
  std::map<std::string, PlausibleRange> ranges;  // canonical mnemonic -> range
  double holdLastGood_s = 30.0;  // a rejected or missing value falls back to the last good one
  int holdLastGoodFrames = 30;   // the same limit for frames without time (depth logs)
};

struct RigStateThresholds {
  double onBottomTolerance_m = 0.3;  // hole depth - bit depth within this: bit on bottom
  double onBottomWob_N = 5e3;        // and WOB above this
  double rotating_rpm = 5.0;
  double circulatingFlow_L_min = 20.0;
  double trippingSpeed_m_s = 0.05;   // bit (or block) speed above this, off bottom: tripping
  double inSlipsHookload_N = 150e3;  // hookload below this: the string hangs in the slips
};

struct FrictionWindowConfig {
  int frames = 10;                   // frames in a steady window (one estimate per window)
  double maxRpmVariation = 0.05;     // (max - min) / mean of RPMA over the window
  double maxTorqueVariation = 0.10;  // (max - min) / mean of TQA over the window
};

struct TelemetryConfig {
  ConditioningConfig conditioning;
  RigStateThresholds rigState;
  FrictionWindowConfig friction;
  std::size_t maxIssuesPerAdvisory = 20;  // then a count of the rest (bounded answers)
};

// The compiled-in defaults (the text of models/telemetry/rig-defaults.yaml).
const std::string& defaultTelemetryYaml();
const TelemetryConfig& defaultTelemetryConfig();
// Defaults overridden by the keys present in `yaml`; InputError names the key path, its value
// and the allowed range for anything wrong (unknown key, unknown mnemonic or unit, lo > hi).
TelemetryConfig telemetryConfigFromText(const std::string& yaml, const std::string& source);
TelemetryConfig loadTelemetryConfig(const std::string& path);

}  // namespace annulus::telemetry
