#pragma once
// Cased and open-hole friction coefficients from surface measurements (docs/torque-drag.md
// sec. 8): bounded weighted least squares over pick-up / slack-off hookloads and rotating
// off-bottom torque at one or more bit depths, with the 1-sigma of each coefficient from the
// measurement noise (the inverse of J^T W J at the optimum).
#include <optional>
#include <string>
#include <vector>

#include "annulus/well/torque_drag.hpp"

namespace annulus::well {

struct SurfaceMeasurement {
  double bitDepth_m = 0.0;
  std::optional<double> pickUpHookload_N, slackOffHookload_N, rotatingTorque_Nm;
  // A torque taken while drilling: the weight on bit and the bit torque of that figure (both 0:
  // rotating off bottom).
  double weightOnBit_N = 0.0;
  double bitTorque_Nm = 0.0;
  // An interval whose friction torque is given (the surrogate's section, section.hpp): held in
  // the torque figure, no soft-string friction inside it.
  std::optional<Operation::TorqueInterval> section{};
};

struct FrictionCalibrationOptions {
  double lowerBound = 0.0, upperBound = 1.0;  // for both coefficients
  double hookloadSigma_N = 5000.0;            // measurement noise, 1 sigma
  double torqueSigma_Nm = 500.0;
  int maxIterations = 50;
  // false: that coefficient is held at the well's own (reported as not identifiable); a stream
  // fits the coefficient of the hole at the bit from one figure at a time.
  bool fitCased = true, fitOpen = true;
  TorqueDragOptions torqueDrag;
};

struct FrictionCalibration {
  double cased = 0.0, open = 0.0;  // estimates (the well's own where not identifiable)
  // 1 sigma; infinity where not identifiable, or where the figures cannot separate the two
  // (a single hookload with both cased and open hole in reach).
  double casedSigma = 0.0, openSigma = 0.0;
  bool casedIdentifiable = false, openIdentifiable = false;
  bool casedAtBound = false, openAtBound = false;
  double rmsNormalisedResidual = 0.0;  // sqrt(mean(((model - measured) / sigma)^2))
  int iterations = 0;
  int residuals = 0;
};

// InputError naming "measurements[i]..." for a bit depth outside the hole or a measurement
// with no figure, or "measurements" when there is none.
FrictionCalibration calibrateFriction(const Well& w,
                                      const std::vector<SurfaceMeasurement>& measurements,
                                      const FrictionCalibrationOptions& o = {});

}  // namespace annulus::well
