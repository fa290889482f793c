#pragma once
// What the surrogate answers at an operating point: estimates with their uncertainty, the wet
// natural modes and the resonance risk. SI units, the unit in every name. Vocabulary below both
// engine/rom (which computes it) and engine/advisory (which serves it).
#include <string>
#include <vector>

namespace annulus {

struct Estimate {
  double mean = 0.0;
  double std = 0.0;  // predictive standard deviation (1 sigma)
};

struct NaturalMode {
  double frequency_Hz = 0.0;
  std::string kind;  // "lateral", "torsional", "axial"
};

enum class RiskLevel { Low, Moderate, High };
const char* toString(RiskLevel level);

struct RpmWindow {
  double from_rpm = 0.0;
  double to_rpm = 0.0;
};

struct ResonanceRisk {
  double score = 0.0;  // 0 (far from every mode) .. 1 (on a mode)
  RiskLevel level = RiskLevel::Low;
  int nearestMode = 0;  // 1-based mode index
  double nearestModeFrequency_Hz = 0.0;
  std::string nearestExcitation;  // "1x", "2x", "bit_blades", "backward_whirl"
  double nearestExcitationFrequency_Hz = 0.0;
  double margin = 0.0;  // |f_exc - f_mode| / f_mode
  std::vector<RpmWindow> safeRpmWindows;
};

struct Prediction {
  Estimate frictionTorque_Nm;
  Estimate deviationAngle_deg;
  Estimate sfed_J_per_m;
  Estimate tree_J;
  Estimate contactForce_N;
  std::vector<NaturalMode> modes;  // wet, at the operating point
  ResonanceRisk risk;
  bool inEnvelope = true;
  std::vector<std::string> outOfEnvelope;  // which inputs are outside the calibrated box, and how
  double uncertaintyWidening = 1.0;        // factor applied to every std (1 inside the envelope)
  bool recomputationSuggested = false;     // outside the envelope: run the full coupled solver here
  std::string modelName;
  std::string modelVersion;
};

// The first non-finite number of a prediction, by field name ("modes[2]", "resonance", ...);
// empty when all are finite. A model must never send NaN out: the service answers INTERNAL and
// the telemetry pipeline reports the frame instead.
std::string firstNonFiniteField(const Prediction& p);

}  // namespace annulus
