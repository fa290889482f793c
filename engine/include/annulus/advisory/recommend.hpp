#pragma once
// Setpoint optimisation over the reduced-order model (docs/design.md "Advisory"): search the
// controllable setpoints within the rig's limits for the lowest friction torque or TREE with
// LOW resonance risk, and explain the answer.
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "annulus/advisory/rules.hpp"
#include "annulus/advisory/types.hpp"

namespace annulus::advisory {

using PredictFn = std::function<Prediction(const OperatingPoint&)>;

enum class Objective { FrictionTorque, Tree };
const char* toString(Objective o);

struct Range {
  double min = 0.0;
  double max = 0.0;
};

// The rig's limits given with the request. A setpoint whose range has min == max is held fixed.
struct RigLimits {
  Range rotarySpeed_rpm{0.0, 800.0};
  Range flowRate_L_min{30.0, 70.0};
  Range kinematicViscosity_m2_s{1e-6, 9e-5};
  Range density_kg_m3{1000.0, 1400.0};
  double maxPumpPressure_Pa = 0.0;        // 0: no limit
  double minAnnularVelocity_m_s = 0.0;    // hole cleaning; 0: no limit
  double maxAbsDeviationAngle_deg = 0.0;  // 0: no limit
};

// Geometry the constraints need (from the model's string/hole geometry).
struct AdvisoryGeometry {
  double annularArea_m2 = 0.0;
};

struct RecommendRequest {
  OperatingPoint current;
  RigLimits limits;
  Objective objective = Objective::FrictionTorque;
  AdvisoryGeometry geometry;
  std::chrono::microseconds budget{5000};  // wall-clock budget of the search
  int maxEvaluations = 400;
};

struct SingleChange {
  std::string setpoint;  // "rotary_speed_rpm", "flow_rate_L_min", ...
  double from = 0.0;
  double to = 0.0;
  Estimate improvement;  // objective decrease (positive = better), with its 1-sigma
};

struct RuleAdvice {
  std::string id, title, severity, action, rationale, source;
  std::vector<std::string> matched;
};

struct Recommendation {
  OperatingPoint best;
  Prediction bestPrediction;
  Prediction currentPrediction;
  Estimate currentObjective;
  Estimate bestObjective;
  Estimate improvement;  // current - best (positive = better), 1-sigma
  double improvementFraction = 0.0;
  std::vector<SingleChange> singleChanges;  // the two or three that give most of it
  std::vector<RuleAdvice> rules;            // the study's strategies that apply here
  bool feasibleFound = false;               // a point meeting every constraint was found
  bool currentFeasible = false;
  bool outsideEnvelope = false;
  bool recomputationSuggested = false;
  std::vector<std::string> reasons;  // human-readable explanation, in order
  int evaluations = 0;
  double elapsed_s = 0.0;
};

// Estimated pump pressure at a candidate, scaled from the current reading with turbulent
// (Blasius) pressure-loss scaling dp ~ rho^0.75 mu^0.25 Q^1.75. An approximation: the model does
// not predict pump pressure, and this keeps candidates within the stated limit conservatively.
double scaledPumpPressure_Pa(const OperatingPoint& current, const OperatingPoint& candidate);

// Validates the request (InputError naming each field) and searches. Deterministic.
Recommendation recommend(const RecommendRequest& req, const PredictFn& predict,
                         const RuleSet* rules = nullptr);

}  // namespace annulus::advisory
