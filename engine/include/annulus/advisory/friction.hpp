#pragma once
// Friction coefficient from measured surface torque, by inverting the model (docs/design.md
// "Advisory"), and its smoothed trend with drift alerts for telemetry streams.
#include <deque>
#include <optional>
#include <string>

#include "annulus/advisory/recommend.hpp"

namespace annulus::advisory {

struct FrictionMeasurement {
  OperatingPoint point;           // rpm, feed, fluid state; its frictionCoefficient is ignored
  double surfaceTorque_Nm = 0.0;  // measured at the top drive
  double sealTorque_Nm = 0.0;     // rig no-load torque (seal friction), subtracted
  double bitFrictionCoefficient = 0.0;  // bit-rock; with feed gives the bit torque
  double bitRadius_m = 0.0;     // bit torque = (2/3) mu_bit WOB r_bit (uniform pressure disc)
  double torqueNoise_Nm = 0.0;  // 1-sigma of the measurement, widens the interval
};

struct FrictionEstimate {
  double frictionCoefficient = 0.0;
  double lower95 = 0.0;  // 95% interval from the model's predictive sd and the measurement noise
  double upper95 = 0.0;
  double wallTorque_Nm = 0.0;  // the measured torque attributed to wall friction
  double bitTorque_Nm = 0.0;
  bool atBound = false;  // the measured torque is outside what the model spans in mu
  std::string note;
};

// mu is searched in [muMin, muMax] (the model's envelope for friction), by bisection on the
// predicted friction torque, which increases with mu. Throws InputError for bad measurements.
FrictionEstimate estimateFriction(const FrictionMeasurement& m, const PredictFn& predict,
                                  double muMin, double muMax);

// Exponentially weighted trend of the estimated coefficient with a drift alert against the
// baseline (the mean over the first `baselineSamples` estimates).
class FrictionTrend {
 public:
  struct Config {
    double smoothing = 0.2;  // EWMA weight of the newest estimate
    int baselineSamples = 10;
    double driftThreshold = 0.05;  // absolute change of mu that raises the alert
  };
  FrictionTrend() : FrictionTrend(Config{}) {}
  explicit FrictionTrend(Config c) : cfg_(c) {}

  struct State {
    double smoothed = 0.0;
    std::optional<double> baseline;
    double drift = 0.0;  // smoothed - baseline
    bool alert = false;
    std::string message;
  };
  State add(double frictionCoefficient);

 private:
  Config cfg_;
  int count_ = 0;
  double sum_ = 0.0;
  double smoothed_ = 0.0;
  std::optional<double> baseline_;
};

}  // namespace annulus::advisory
