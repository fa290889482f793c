#pragma once
// Value types of the advisory facade (what rig software sends and gets back). SI units, the
// unit in every name. Shared by engine/advisory, engine/rom and service/ (which maps them to proto).
#include <string>
#include <utility>
#include <vector>

namespace annulus {

// The operating point a prediction is asked for. Geometry is fixed per model.
struct OperatingPoint {
  double rotarySpeed_rpm = 0.0;
  double feedForce_N = 0.0;
  double flowRate_L_min = 0.0;
  double kinematicViscosity_m2_s = 1e-6;
  double density_kg_m3 = 1000.0;
  double frictionCoefficient = 0.3621;
  double formationModulus_Pa = 52e9;
  double pumpPressure_Pa = 0.5e6;
};

struct Estimate {
  double mean = 0.0;
  double std = 0.0;  // predictive standard deviation (1 sigma)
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
  int nearestMode = 0;                  // 1-based mode index
  double nearestModeFrequency_Hz = 0.0;
  std::string nearestExcitation;        // "1x", "2x", "bit_blades", "backward_whirl"
  double nearestExcitationFrequency_Hz = 0.0;
  double margin = 0.0;                  // |f_exc - f_mode| / f_mode
  std::vector<RpmWindow> safeRpmWindows;
};

struct NaturalMode {
  double frequency_Hz = 0.0;
  std::string kind;  // "lateral", "torsional", "axial"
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

struct ModelInfo {
  std::string name;
  std::string version;
  std::string path;
  std::string schemaVersion;
  std::string createdAt;  // ISO 8601
  std::string solverVersion;
  int trainingRuns = 0;
  std::vector<std::pair<std::string, std::pair<double, double>>> envelope;  // input -> [lo, hi]
};

}  // namespace annulus
